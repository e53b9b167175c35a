"""PI2-CMA: per-step PI2 with covariance matrix adaptation (Stulp and Sigaud 2012).

The mean is updated as by the project's per-step PI2 (:mod:`rcmskill.learning.pi2`, eqs. 12-15):
``K`` rollouts of ``theta + eps_k`` in one batch, the cost-to-go ``S_{i,k}`` from every step (the
immediate and terminal costs of :meth:`Problem.cost` plus the control cost
``1/2 (omega + M_i eps)^T R (omega + M_i eps)`` through
``M_i = R^-1 h_i h_i^T / (h_i^T R^-1 h_i)``),
per-step probabilities ``P_{i,k}``, the projected per-step update
``delta_i = sum_k P_{i,k} M_i eps_k`` averaged over time with the weights ``(N - i) w_{j,i}`` of
eq. (14); the goal moves by ``sum_k P_{0,k} eps^g_k``; the update is projected onto the held
start.

The covariance is adapted per step, ``Sigma_i = sum_k P_{i,k} eps_k eps_k^T`` around the old
mean, and averaged over time with eq. (14)'s weights. For a single basis function ``j`` that is
eq. (14) itself, ``[Sigma]_jj = sum_i u_{ij}^2 [Sigma_i]_jj`` with
``u_{ij}^2 = (N - i) w_{j,i} / sum_l (N - l) w_{j,l}``; between two, the weights are
``u_{ij} u_{il}``:

``Sigma = sum_i D_i Sigma_i D_i``, ``D_i = diag(u_i)``,

a sum of congruences, so positive semi-definite. With equal costs it is the sample covariance
times (element-wise) ``U^T U``, whose diagonal is 1: the variances are kept and only the
correlations of basis functions active at different times are tapered, as in covariance
localisation. The goal's weight is all at ``i = 0``, where its probabilities are taken. The
samples enter unprojected (``eps_k``, not ``M_i eps_k``): each ``M_i eps_k`` is rank one per
axis, and their time average would shrink the covariance by a fixed factor even when all
rollouts cost the same. The estimate is then low-pass filtered and bounded as in PI-BB
(:mod:`._covariance`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._settings import positive, setting
from ..core.dmp import _flush_subnormals
from ._gaussian import GaussianLearner, GaussianSettings
from .pi2 import cost_to_go, probabilities

__all__ = ["PI2CMA", "PI2CMASettings"]


@dataclass
class PI2CMASettings(GaussianSettings):
    """Settings of :class:`PI2CMA` (and its exploration's, :class:`~._gaussian.GaussianSettings`).

    The defaults (the exploration's are those of :class:`~._gaussian.GaussianSettings`) were
    tuned on the new-RCM task (learner seeds 1000-1003, 5,000 rollouts): few rollouts per
    update in mirrored pairs, a mild ``lambda``, a diagonal covariance adapted at rate 0.5 (a
    full one collapses sooner, a per-axis one is no better).

    Attributes
    ----------
    lam : float
        Inverse temperature ``lambda`` of the per-step probabilities (> 0).
    """

    lam: float = setting(3.0, rule=positive)


class _Steps:
    """The per-step quantities of a problem's DMP that every update reuses.

    Attributes
    ----------
    basis_t : ndarray, shape (n_basis, n_steps)
        ``h_t`` per column.
    r_inv : ndarray, shape (n_basis,)
        Diagonal of ``R^-1`` up to ``r a_d^2`` (which cancels in ``M_t``): ``c_j^-2``.
    q : ndarray, shape (n_steps,)
        ``h_t^T R^-1 h_t`` with that ``R^-1``.
    activations : ndarray, shape (n_steps, n_basis)
        ``w_{j,t}`` of eq. (14).
    u : ndarray, shape (n_steps, n_basis + 1)
        ``u_{ij}``: square roots of eq. (14)'s normalised time weights per basis function; the
        last column is the goal's (all at ``i = 0``).
    column : ndarray of int, shape (n_params,)
        The column of ``u`` of every parameter.
    update : ndarray, shape (n_basis, n_steps)
        Eq. (14)'s time average of the projected update, as one matrix (that of
        :meth:`rcmskill.learning.pi2.PI2.bind`): ``delta omega_d = y_d @ update.T``.
    pairs : ndarray, shape (n_steps, n_pairs)
        ``u_{ij} u_{il}`` of every pair of columns ``j <= l`` that overlap in time, so that
        ``G_k = U^T diag(P_k) U`` is one product for all rollouts, ``P @ pairs``.
    pair_of : ndarray of int, shape (n_params, n_params)
        The pair of every two parameters (``n_pairs``: a pair that does not overlap, zero).
    """

    def __init__(self, problem) -> None:
        dmp = problem.dmp
        h = dmp.basis
        n, b = h.shape
        self.basis_t = np.ascontiguousarray(h.T)
        self.r_inv = dmp.centers**-2.0
        self.q = np.sum(h * h * self.r_inv, axis=1)
        self.activations = dmp.activations()
        W = (n - np.arange(n))[:, None] * self.activations
        self.u = np.zeros((n, b + 1))
        self.u[:, :b] = np.sqrt(W / W.sum(axis=0))
        # weights below 1e-8 (1e-16 of a basis function's total) are a basis function far from
        # its centre: nothing to the average, but their products are subnormal numbers, which
        # made every later operation on the covariance (its eigendecomposition) 30 times slower
        self.u[self.u < 1e-8] = 0.0
        self.u[0, b] = 1.0
        column = np.tile(np.arange(b), problem.dim)
        if problem.learn_goal:
            column = np.r_[column, np.full(problem.dim, b)]
        self.column = column
        self.half_r_a2 = 0.5 * problem.control_weight * problem.scale**2  # (dim,)
        self.c2 = dmp.centers**2
        self.update = _flush_subnormals((W * h * self.r_inv).T / W.sum(axis=0)[:, None])
        j, k = np.nonzero(np.triu((self.u != 0).T.astype(float) @ (self.u != 0)))
        self.pairs = np.ascontiguousarray(self.u[:, j] * self.u[:, k])
        pair = np.full((b + 1, b + 1), len(j))
        pair[j, k] = pair[k, j] = np.arange(len(j))
        self.pair_of = pair[np.ix_(column, column)]


class PI2CMA(GaussianLearner):
    """Per-step PI2 whose exploration covariance is adapted (or decays); see
    :class:`GaussianLearner` for what it reports."""

    name = "pi2_cma"
    Settings = PI2CMASettings

    def _start(self, problem, noise: float, goal_noise: float, rng) -> dict:
        return {**super()._start(problem, noise, goal_noise, rng), "steps": _Steps(problem)}

    def _ask(self, state, update: int, rng) -> np.ndarray:
        space, mean = state["space"], state["mean"]
        eps = space.step(self._draw(state, rng))  # (K, n_params), every row with A eps = 0
        state["eps"] = eps
        return np.vstack([space.theta(mean), space.theta(mean) + eps])  # row 0: the mean

    def _tell(self, state, theta, rollout) -> tuple[float, np.ndarray]:
        problem, steps, eps = state["problem"], state["steps"], state["eps"]
        r = problem.cost(rollout)
        J0 = r[0].sum() + problem.control_cost(theta[:1])[0]
        he = self._h_eps(problem, steps, eps)  # (K, dim, N)
        S = cost_to_go(r[1:] + self._control(problem, steps, theta[0], he))
        P = probabilities(S, self.settings.lam)
        step = self._mean_step(problem, steps, eps, he, P)
        state["mean"] = state["mean"] + state["space"].coordinates(step)
        space, half = state["space"], self.settings.mirrored
        self._explore(
            state,
            lambda: space.covariance(self._covariance(steps, eps, P, half)),
            lambda: space.block_variances(self._covariance(steps, eps, P, half, space.columns)),
        )
        return float(J0), S[:, 0]  # each rollout's cost-to-go from the start

    @staticmethod
    def _h_eps(problem, steps: _Steps, eps: np.ndarray) -> np.ndarray:
        """``h_t^T eps_{k,d}``: shape (K, dim, n_steps)."""
        omega, _ = problem.split(eps)
        return omega @ steps.basis_t

    @staticmethod
    def _control(problem, steps: _Steps, theta: np.ndarray, he: np.ndarray) -> np.ndarray:
        """``1/2 (omega + M_t eps)^T R (omega + M_t eps)`` per rollout and step, (K, n_steps).

        With ``R_d = r a_d^2 diag(c_j^2)`` and ``R^-1`` proportional to ``diag(c_j^-2)``:
        ``r a_d^2 / 2 (sum_j c_j^2 omega_j^2 + (h.e + 2 h.omega)(h.e) / q_t)`` summed over ``d``.
        """
        omega, _ = problem.split(theta)  # (dim, B)
        ww = np.sum(steps.c2 * omega**2, axis=1) @ steps.half_r_a2
        hw = omega @ steps.basis_t  # (dim, N)
        cross = np.einsum("d,kdt->kt", steps.half_r_a2, (he + 2.0 * hw) * he)
        return ww + cross / steps.q

    @staticmethod
    def _mean_step(problem, steps: _Steps, eps, he, P) -> np.ndarray:
        """Eqs. (13)-(14), ``sum_i (N - i) w_{j,i} [sum_k P_{i,k} M_i eps_k]_j / ...``.

        Returns the parameter change, shape (n_params,), before the start is held.
        """
        y = np.einsum("kt,kdt->dt", P, he) / steps.q  # (dim, N)
        d_omega = y @ steps.update.T  # the time average of eq. (14) of R^-1 h_i y_i
        _, eps_goal = problem.split(eps)
        d_goal = P[:, 0] @ eps_goal if problem.learn_goal else None
        return problem.join(d_omega, d_goal)

    @staticmethod
    def _covariance(
        steps: _Steps, eps: np.ndarray, P: np.ndarray, mirrored: bool = False, blocks=None
    ):
        """``sum_i D_i (sum_k P_{i,k} eps_k eps_k^T) D_i``: shape (n_params, n_params); or, for
        ``blocks`` (a list of index arrays), the list of its diagonal blocks
        ``Sigma[c][:, c]`` (all a diagonal exploration needs).

        With mirrored samples (``eps_{k + K/2} = -eps_k``) the two of a pair share
        ``eps_k eps_k^T``, so their weights are added first: half the products.
        """
        # G_k = U^T diag(P_k) U over the pairs of basis functions (and the goal) that overlap
        if mirrored:
            half = len(eps) // 2
            P, eps = P[:half] + P[half:], eps[:half]
        g = P @ steps.pairs  # (K, n_pairs)
        g = np.concatenate([g, np.zeros((len(g), 1))], axis=1)  # the pair that does not overlap
        if blocks is None:
            return np.einsum("kp,kq,kpq->pq", eps, eps, g[:, steps.pair_of])
        return [
            np.einsum("kp,kq,kpq->pq", eps[:, c], eps[:, c], g[:, steps.pair_of[np.ix_(c, c)]])
            for c in blocks
        ]
