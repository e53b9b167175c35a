"""Per-time-step PI2 (eqs. 11-15, Algorithm 1) learning a DMP's shape and goal together.

:class:`PI2` learns a :class:`rcmskill.learning.problem.Problem` (the DMP, the cost, the start, the
parameters to change) and returns a :class:`rcmskill.learning.result.LearningResult`, as every
:class:`~rcmskill.learning.base.Learner` does.

One update (Algorithm 1): draw ``K`` noisy parameter vectors
``theta_k = omega + eps_k`` with ``eps_k ~ N(0, sigma^2 Sigma)`` (constant over the
movement, Theodorou, Buchli and Schaal 2010); roll them out in one batch; form
the cost-to-go ``S_{i,k}`` from every step ``i`` (eq. 12: immediate costs, the
terminal cost and the control cost through the projection ``M_t``); turn it
into probabilities over rollouts at every step,
``P_{i,k} = exp(-lambda (S_{i,k} - min_k S_i) / (max_k S_i - min_k S_i))``
normalised (eq. 13, ``lambda`` standing for the paper's ``1/gamma``); project the
noise per step, ``delta omega_i = sum_k P_{i,k} M_i eps_k`` (eq. 13); average over
time with weights ``(N - i) w_{j,i}`` (eq. 14); ``omega <- omega + delta omega`` (eq. 15).

The paper's extension learns the goal too: ``g`` is perturbed in every rollout,
``g_k = g + eps^g_k``, and moved by ``sum_k P_{0,k} eps^g_k`` (the probabilities
of the whole movement). The forcing term's factor ``a`` stays the nominal one
(:meth:`rcmskill.core.dmp.DMP.rollout`), so a goal perturbation moves the attractor.

Notation: ``N`` steps, ``B`` basis functions, ``D`` dimensions, ``K`` rollouts.
With ``R = r diag((c_j a_d)^2)`` (``c_j`` the basis centres, ``a_d`` the
forcing scale) the exploration covariance ``Sigma = diag((c_j a_d)^-2)`` is
``R^-1`` up to a factor, as PI2 assumes, and ``sigma`` is in metres of forcing
term. The scaling by ``c_j^-1`` undoes part of the phase that ``h`` carries, not all of
it: with the default basis (whose kernels are not local in time, see
:class:`rcmskill.core.dmp.DMPSettings`) the standard deviation of ``h_t^T eps`` is
0.77 ``sigma`` at the first step, 0.20 ``sigma`` at mid-movement and 0.10 ``sigma`` at
the last.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._settings import fraction, integer, positive, setting
from ..core.dmp import DMP, Rollout, _flush_subnormals
from .base import Learner

__all__ = [
    "PI2",
    "PI2Settings",
    "Update",
    "cost_to_go",
    "probabilities",
    "projection",
    "shape_noise",
    "time_average",
]


def cost_to_go(r: np.ndarray) -> np.ndarray:
    """``S_i = sum_{t >= i} r_t`` (eq. 12), per rollout.

    Parameters
    ----------
    r : ndarray, shape (n_rollouts, n_steps)
        Cost of every step, terminal cost included at the last.

    Returns
    -------
    S : ndarray, shape (n_rollouts, n_steps)
    """
    r = np.asarray(r, dtype=float)
    S = np.empty(r.shape)
    # summed from the last step back and written back to front, so that S is contiguous
    np.cumsum(r[:, ::-1], axis=1, out=S[:, ::-1])
    return S


def probabilities(S: np.ndarray, lam: float) -> np.ndarray:
    """Per-step probabilities of the rollouts (eq. 13, Algorithm 1 step 1).

    Parameters
    ----------
    S : ndarray, shape (n_rollouts, n_steps)
        Cost-to-go.
    lam : float
        Inverse temperature of the normalised exponent (the paper's ``1/gamma``).

    Returns
    -------
    P : ndarray, shape (n_rollouts, n_steps)
        Non-negative, summing to one over rollouts at every step; uniform where
        all rollouts cost the same.
    """
    lo = S.min(axis=0)
    span = S.max(axis=0)
    span -= lo
    span[span <= 0] = 1.0
    e = S - lo
    e *= -lam / span
    np.exp(e, out=e)
    e /= e.sum(axis=0)
    return e


def projection(h: np.ndarray, r_inv: np.ndarray) -> np.ndarray:
    """The projection ``M_t = R^-1 h_t h_t^T / (h_t^T R^-1 h_t)`` of eq. (12).

    Parameters
    ----------
    h : ndarray, shape (n_steps, n_basis)
    r_inv : ndarray, shape (n_basis,)
        Diagonal of ``R^-1``.

    Returns
    -------
    M : ndarray, shape (n_steps, n_basis, n_basis)
        One matrix per step (for inspection and tests; the update itself never
        forms them).
    """
    rh = h * r_inv
    return rh[:, :, None] * h[:, None, :] / np.sum(rh * h, axis=1)[:, None, None]


def time_average(delta: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The time average of eq. (14).

    Parameters
    ----------
    delta : ndarray, shape (n_steps, dim, n_basis)
        Per-step updates ``delta omega_{t_i}``.
    w : ndarray, shape (n_steps, n_basis)
        Basis activations ``w_{j, t_i}``.

    Returns
    -------
    ndarray, shape (dim, n_basis)
        ``sum_i (N - i) w_{j,i} [delta omega_i]_j / sum_i (N - i) w_{j,i}``.
    """
    n = delta.shape[0]
    W = (n - np.arange(n))[:, None] * w
    return np.einsum("tj,tdj->dj", W, delta) / W.sum(axis=0)


def shape_noise(
    dmp: DMP, a: np.ndarray, sigma: float, rng: np.random.Generator, n: int
) -> np.ndarray:
    """Draws of ``N(0, sigma^2 Sigma)`` on ``omega`` with ``Sigma = diag((c_j a_d)^-2)``.

    Parameters
    ----------
    dmp : DMP
    a : ndarray, shape (dim,)
        Forcing factor.
    sigma : float
        Standard deviation in metres of forcing term.
    rng : numpy.random.Generator
    n : int
        Number of draws.

    Returns
    -------
    eps : ndarray, shape (n, dim, n_basis)
    """
    sd = sigma / (np.abs(a)[:, None] * dmp.centers[None, :])
    return sd * rng.standard_normal((n, len(a), dmp.n_basis))


@dataclass(frozen=True)
class Update:
    """The outcome of one PI2 update.

    Attributes
    ----------
    omega : ndarray, shape (dim, n_basis)
        Updated shape parameters (eq. 15).
    goal : ndarray, shape (dim,)
        Updated goal.
    rollout : Rollout
        The batch, shape (1 + n_rollouts, n_steps, dim): row 0 is the noise-free
        rollout of the parameters before the update.
    cost_to_go : ndarray, shape (1 + n_rollouts, n_steps)
    probabilities : ndarray, shape (n_rollouts, n_steps)
    reuse : tuple or None
        ``(theta, goal)`` of the best rollouts, for the next update.
    """

    omega: np.ndarray
    goal: np.ndarray
    rollout: Rollout
    cost_to_go: np.ndarray
    probabilities: np.ndarray
    reuse: tuple | None


@dataclass
class PI2Settings:
    """Settings of :class:`PI2` (Algorithm 1); the defaults are the original-RCM task's.

    Attributes
    ----------
    n_rollouts : int
        ``K`` noisy rollouts per update (>= 2).
    lam : float
        Inverse temperature ``lambda`` (> 0), the paper's ``1/gamma`` (10 is the usual choice).
    noise_decay : float
        The exploration is multiplied by this after every update, in (0, 1].
    n_reuse : int
        Best rollouts of the previous update kept in the next (0 <= n_reuse < n_rollouts).
    """

    n_rollouts: int = setting(10, rule=integer(2, 100_000))
    lam: float = setting(10.0, rule=positive)
    noise_decay: float = setting(0.995, rule=fraction)
    n_reuse: int = setting(0, rule=integer(0, 100_000))


class PI2(Learner):
    """Per-time-step PI2 (Algorithm 1) on a :class:`~rcmskill.learning.problem.Problem`.

    Every update is one batch rollout of the noise-free mean and ``K`` noisy rollouts.

    Parameters
    ----------
    settings : PI2Settings, optional
        ``n_rollouts``, ``lam``, ``noise_decay``, ``n_reuse`` (a task's settings, which extend
        them, will do: ``PI2(NewTask())``).
    uniform : bool
        Weigh every rollout equally instead of by eq. (13): the control run, with the same
        exploration schedule and no learning (the mean then random-walks).
    **changes
        Fields of the settings to change (``PI2(n_rollouts=40, lam=3.0)``).

    Notes
    -----
    The problem supplies the rest: the DMP and the cost, the start ``x0``, the forcing factor
    ``a`` (held while the goal is learned), the control cost's ``r`` in
    ``R = r diag((c_j a_d)^2)``, whether the goal is learned (the paper's extension) and
    ``fix_start``: explore and update only in the null space of ``h(s_0)``, so that the forcing
    term at ``t = 0``, and with it the start at rest, never changes (with the stiff spring of
    eq. (1), ``K_p = 1`` per sample^2, any change of ``F_0`` is a jump of that size within ten
    samples). ``noise`` in :meth:`run` is the initial ``sigma``; the result's ``noise`` holds
    ``sigma`` at each update.
    """

    name = "pi2"
    Settings = PI2Settings

    def __init__(self, settings: PI2Settings | None = None, *, uniform: bool = False, **changes):
        self.uniform = bool(uniform)
        super().__init__(settings, **changes)
        s = self.settings
        self.n_rollouts, self.n_reuse = int(s.n_rollouts), int(s.n_reuse)
        self.lam, self.noise_decay = float(s.lam), float(s.noise_decay)
        self.problem = None

    def _validate(self) -> None:
        s = self.settings
        if not s.n_reuse < s.n_rollouts:
            raise ValueError(
                f"PI2 setting n_reuse={s.n_reuse!r} is invalid: it must be in [0, n_rollouts)"
            )

    # -- the problem's precomputed operands --------------------------------------------------
    def bind(self, problem) -> PI2:
        """Precompute the problem's operands of eqs. (12)-(14); returns ``self``."""
        self.problem = problem
        dmp: DMP = problem.dmp
        self.dmp, self.cost, self.x0 = dmp, problem.cost, problem.x0
        self.scale, self.learn_goal = problem.scale, problem.learn_goal
        self.control_weight, self.fix_start = problem.control_weight, problem.fix_start
        h = dmp.basis
        self._basis_t = _flush_subnormals(np.array(h.T, order="C"))  # (B, N), for products
        self._r_inv = dmp.centers**-2.0  # diagonal of R^-1 up to r a_d^2 (cancels in M_t)
        self._c2 = dmp.centers**2  # diagonal of R up to r a_d^2
        self._rh0 = self._r_inv * h[0]  # R^-1 h_0, the Sigma-metric projection of M_0 (eq. 12)
        self._h0_rh0 = h[0] @ self._rh0  # h_0^T R^-1 h_0
        self._q = np.sum(h * h * self._r_inv, axis=1)  # h_t^T R^-1 h_t, (N,)
        n = dmp.n_steps
        W = (n - np.arange(n))[:, None] * dmp.activations()  # eq. (14) weights, (N, B)
        self._update_matrix = _flush_subnormals((W * h * self._r_inv).T / W.sum(axis=0)[:, None])
        return self

    # -- one update ---------------------------------------------------------------------
    def _hold_start(self, theta: np.ndarray) -> np.ndarray:
        """Remove the part of ``theta`` (..., n_basis) that changes ``h_0^T theta``."""
        if not self.fix_start:
            return theta
        return theta - self._rh0 * (theta @ self.dmp.basis[0])[..., None] / self._h0_rh0

    def sample(self, sigma: float, goal_sigma: float, a: np.ndarray, rng: np.random.Generator):
        """Exploration noise of one update.

        Returns
        -------
        eps : ndarray, shape (n_rollouts, dim, n_basis)
            ``N(0, sigma^2 Sigma)``, ``Sigma = diag((c_j a_d)^-2)``.
        eps_goal : ndarray, shape (n_rollouts, dim)
            ``N(0, goal_sigma^2)`` where the goal is learned, else zeros.
        """
        eps = self._hold_start(shape_noise(self.dmp, a, sigma, rng, self.n_rollouts))
        dim = len(a)
        eps_goal = np.zeros((self.n_rollouts, dim))
        if self.learn_goal:
            eps_goal = goal_sigma * rng.standard_normal((self.n_rollouts, dim))
        return eps, eps_goal

    def evaluate(self, omega, goal, eps, eps_goal, a) -> tuple[Rollout, np.ndarray, np.ndarray]:
        """Roll out ``omega + eps_k`` towards ``goal + eps^g_k`` in one batch; cost per step.

        Parameters
        ----------
        omega : ndarray, shape (dim, n_basis)
        goal : ndarray, shape (dim,)
        eps : ndarray, shape (n, dim, n_basis)
        eps_goal : ndarray, shape (n, dim)
        a : ndarray, shape (dim,)

        Returns
        -------
        rollout : Rollout
            Arrays of shape (n, n_steps, dim).
        r : ndarray, shape (n, n_steps)
            Immediate plus terminal cost plus the control cost
            ``1/2 (omega + M_t eps)^T R (omega + M_t eps)`` of eq. (12).
        h_eps : ndarray, shape (n, dim, n_steps)
            ``h_t^T eps_k`` per dimension, which the update reuses; laid out (dim, n,
            n_steps) in memory, so that ``h_eps[:, d]`` is contiguous.
        """
        rollout = self.dmp.rollout(omega + eps, goal + eps_goal, self.x0, scale=a)
        r, h_eps = self._costs(rollout, omega, eps, a)
        return rollout, r, h_eps

    def _costs(self, rollout, omega, eps, a) -> tuple[np.ndarray, np.ndarray]:
        """Per-step cost with the control cost, and ``h_t^T eps_k`` (see :meth:`evaluate`)."""
        r = self.cost(rollout)
        n, dim, b = eps.shape
        # one product, row (d, k) h^T eps_{k,d} at every step
        by_axis = np.ascontiguousarray(eps.transpose(1, 0, 2)).reshape(dim * n, b)
        h_eps = (by_axis @ self._basis_t).reshape(dim, n, -1).transpose(1, 0, 2)
        if self.control_weight > 0:
            self._add_control_cost(r, omega, h_eps, a)
        return r, h_eps

    def _add_control_cost(self, r, omega, h_eps, a) -> None:
        """Add ``1/2 (omega + M_t eps)^T R (omega + M_t eps)`` (eq. 12) to ``r`` (n, N) in place.

        With ``R_d = r diag((c_j a_d)^2)`` and ``R^-1`` proportional to ``diag(c_j^-2)``,

        ``w^T R w + 2 w^T R M e + e^T M^T R M e
        = r a_d^2 (sum_j c_j^2 w_j^2 + (h.e + 2 h.w) (h.e) / q)``, ``q = h^T diag(c^-2) h``,

        summed over the axes ``d`` (a loop over the 3 axes, not over rollouts).
        """
        a2 = 0.5 * self.control_weight * a * a
        ww = np.sum(self._c2 * omega**2, axis=1) @ a2  # scalar
        hw2 = 2.0 * (omega @ self._basis_t)  # 2 h_t^T omega_d, (dim, N)
        per_step = np.empty(r.shape)
        term = np.empty(r.shape)
        for d in range(len(a)):
            he = h_eps[:, d]  # (n, N), contiguous
            out = per_step if d == 0 else term
            np.add(he, hw2[d], out=out)
            out *= a2[d]
            out *= he  # a2_d (h.e + 2 h.w) (h.e)
            if d:
                per_step += term
        per_step /= self._q
        per_step += ww
        r += per_step

    def delta(self, h_eps: np.ndarray, eps_goal: np.ndarray, P: np.ndarray):
        """The parameter change of eqs. (13)-(14) from the rollouts' probabilities.

        Parameters
        ----------
        h_eps : ndarray, shape (n, dim, n_steps)
            ``h_t^T eps_k`` (from :meth:`evaluate`).
        eps_goal : ndarray, shape (n, dim)
        P : ndarray, shape (n, n_steps)

        Returns
        -------
        d_omega : ndarray, shape (dim, n_basis)
        d_goal : ndarray, shape (dim,)
        """
        # M_t eps_k = R^-1 h_t (h_t^T eps_k) / q_t; weight by P_{t,k}, sum over k (eq. 13),
        # then the (N - i) w_{j,i} average of eq. (14) as one matrix product
        y = np.einsum("kt,kdt->dt", P, h_eps)  # (dim, N)
        y /= self._q
        d_omega = y @ self._update_matrix.T
        d_goal = P[:, 0] @ eps_goal if self.learn_goal else np.zeros(eps_goal.shape[1])
        return d_omega, d_goal

    def update(
        self,
        omega: np.ndarray,
        goal: np.ndarray,
        sigma: float,
        goal_sigma: float,
        a: np.ndarray,
        rng: np.random.Generator,
        reuse: tuple[np.ndarray, np.ndarray] | None = None,
        with_mean: bool = True,
    ) -> Update:
        """One update of Algorithm 1: sample, roll out in one batch, weigh, move.

        Parameters
        ----------
        omega : ndarray, shape (dim, n_basis)
        goal : ndarray, shape (dim,)
        sigma, goal_sigma : float
            Exploration of this update (forcing term and goal, metres).
        a : ndarray, shape (dim,)
            Forcing factor.
        rng : numpy.random.Generator
        reuse : (theta, goal) of shapes (n_reuse, dim, n_basis), (n_reuse, dim), optional
            Rollouts kept from the previous update.
        with_mean : bool
            Also roll out the noise-free parameters, as row 0 of the same batch, for the
            learning curve (Algorithm 1 itself does not need it).

        Returns
        -------
        Update
            Without the mean, ``rollout`` and ``cost_to_go`` hold the noisy rollouts only.
        """
        eps, eps_goal, eps_all, eps_goal_all = self._draw(
            omega, goal, sigma, goal_sigma, a, rng, reuse, with_mean
        )
        rollout = self.dmp.rollout(omega + eps_all, goal + eps_goal_all, self.x0, scale=a)
        return self._move(omega, goal, eps, eps_goal, eps_all, rollout, a, int(with_mean))

    def _draw(self, omega, goal, sigma, goal_sigma, a, rng, reuse, with_mean):
        """One update's noise, the reused rollouts' in front; ``*_all`` with the mean's zero row
        first when ``with_mean``."""
        eps, eps_goal = self.sample(sigma, goal_sigma, a, rng)
        if reuse is not None:
            eps[: self.n_reuse] = reuse[0] - omega
            eps_goal[: self.n_reuse] = reuse[1] - goal
        # the noise-free rollout rides in the same batch, as row 0
        if with_mean:
            dim, b = omega.shape
            eps_all = np.concatenate([np.zeros((1, dim, b)), eps])
            eps_goal_all = np.concatenate([np.zeros((1, dim)), eps_goal])
        else:
            eps_all, eps_goal_all = eps, eps_goal
        return eps, eps_goal, eps_all, eps_goal_all

    def _move(self, omega, goal, eps, eps_goal, eps_all, rollout, a, m: int) -> Update:
        """Weigh the batch (eqs. 12-13) and move (eqs. 14-15); ``m`` rows of the mean first."""
        r, h_eps = self._costs(rollout, omega, eps_all, a)
        S = cost_to_go(r)
        if self.uniform:
            P = np.full(S[m:].shape, 1.0 / len(S[m:]))
        else:
            P = probabilities(S[m:], self.lam)
        d_omega, d_goal = self.delta(h_eps[m:], eps_goal, P)
        kept = None
        if self.n_reuse:
            best = np.argsort(S[m:, 0])[: self.n_reuse]
            kept = (omega + eps[best], goal + eps_goal[best])
        return Update(omega + self._hold_start(d_omega), goal + d_goal, rollout, S, P, kept)

    # -- the steps of Learner.run -------------------------------------------------------
    def _start(self, problem, noise: float, goal_noise: float, rng) -> dict:
        self.bind(problem)
        omega, goal = (np.array(x) for x in problem.split(problem.theta0))
        return {
            "omega": omega,
            "goal": goal,
            "reuse": None,
            "noise": noise,
            "goal_noise": goal_noise,
        }

    def _scale(self, state, update: int) -> float:
        return self.noise_decay**update

    def _ask(self, state, update: int, rng) -> np.ndarray:
        decay = self.noise_decay**update
        omega, goal = state["omega"], state["goal"]
        eps, eps_goal, eps_all, eps_goal_all = self._draw(
            omega,
            goal,
            state["noise"] * decay,
            state["goal_noise"] * decay,
            self.scale,
            rng,
            state["reuse"],
            True,
        )
        state.update(eps=eps, eps_goal=eps_goal, eps_all=eps_all)
        return self.problem.join(omega + eps_all, goal + eps_goal_all)

    def _tell(self, state, theta, rollout) -> tuple[float, np.ndarray]:
        step = self._move(
            state["omega"],
            state["goal"],
            state["eps"],
            state["eps_goal"],
            state["eps_all"],
            rollout,
            self.scale,
            1,
        )
        state.update(omega=step.omega, goal=step.goal, reuse=step.reuse)
        return float(step.cost_to_go[0, 0]), step.cost_to_go[1:, 0]

    def _mean(self, state) -> np.ndarray:
        return self.problem.join(state["omega"], state["goal"])

    def _snapshot(self, state) -> tuple:
        return state["omega"].copy(), state["goal"].copy(), state["reuse"]

    def _restore(self, state, snapshot) -> None:
        omega, goal, reuse = snapshot
        state.update(omega=omega.copy(), goal=goal.copy(), reuse=reuse)
