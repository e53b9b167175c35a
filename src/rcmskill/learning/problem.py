"""A learning task in the parameters a learner changes, shared by every learner and the optimum.

The parameters are ``theta = (omega, g)``: the DMP's shape ``omega`` of shape (dim, n_basis),
flattened row-major, then the goal ``g`` (dim,) where the task learns it. Every learner
(:mod:`rcmskill.learning`) and :mod:`rcmskill.learning.optimum` see a task only through a
:class:`Problem`: the same rollouts, the same cost, the same constraints.

The cost of a parameter vector is that of its noise-free rollout, the quantity PI2 reports at
every update (eqs. 11-12 with ``eps = 0``):

``J(theta) = sum_t r_t(X) + phi(X_N) + N * 1/2 omega^T R omega``

with ``R = r diag((c_j a_d)^2)`` per dimension (``c_j`` the basis centres, ``a_d`` the forcing
factor). With the start held (``fix_start``) the forcing term at ``t = 0`` stays that of
``theta0``: ``h(s_0)^T omega_d`` is fixed for every dimension ``d``, three linear equalities
``A theta = b``.

With the start, the forcing factor and (unless learned) the goal fixed, the rollout is affine in
``theta`` (eq. 1 is linear): ``X = X_base + J theta`` (:meth:`Problem.path_affine`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.dmp import DMP, Rollout
from .costs import Cost

__all__ = ["Problem"]


@dataclass(frozen=True)
class Problem:
    """A learning task: the DMP, the cost, the start and the parameters to change.

    Attributes
    ----------
    name : str
        ``original_rcm`` or ``new_rcm`` (or any label).
    dmp : DMP
    cost : Cost
        Immediate and terminal cost per rollout and step (:mod:`rcmskill.learning.costs`).
    x0 : ndarray, shape (dim,)
        Start of every rollout.
    goal : ndarray, shape (dim,)
        The task's goal: the rollouts' goal where it is not learned, and the target of the
        terminal cost.
    scale : ndarray, shape (dim,)
        The forcing factor ``a`` (held while the goal is learned).
    theta0 : ndarray, shape (n_params,)
        Where learning starts.
    learn_goal : bool
        Whether ``theta`` carries the goal.
    control_weight : float
        ``r`` of the control cost.
    fix_start : bool
        Hold ``h(s_0)^T omega`` at its value in ``theta0``.
    rcm : ndarray, shape (dim,), optional
        The port the task's path must pass (for reports; the cost holds it where it counts).
    task : settings, optional
        The task's settings it was made with (:class:`~rcmskill.learning.tasks.NewTask`,
        :class:`~rcmskill.learning.tasks.OriginalTask`): the budget and the initial exploration
        :func:`~rcmskill.learning.tasks.learn` uses.
    """

    name: str
    dmp: DMP
    cost: Cost
    x0: np.ndarray
    goal: np.ndarray
    scale: np.ndarray
    theta0: np.ndarray
    learn_goal: bool
    control_weight: float
    fix_start: bool
    rcm: np.ndarray | None = None
    task: object = field(default=None, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        for name in ("x0", "goal", "scale", "theta0"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=float))
        if self.rcm is not None:
            object.__setattr__(self, "rcm", np.asarray(self.rcm, dtype=float))
        if self.theta0.shape != (self.n_params,):
            raise ValueError(
                f"theta0 has shape {self.theta0.shape}, expected ({self.n_params},) for "
                f"{self.dim} x {self.dmp.n_basis} weights"
                + (" and a goal" if self.learn_goal else "")
            )
        if not (np.isfinite(self.control_weight) and self.control_weight >= 0):
            raise ValueError(f"control_weight={self.control_weight!r} must be finite and >= 0")

    # -- the parameterisation -----------------------------------------------------------------
    @property
    def dim(self) -> int:
        return len(self.x0)

    @property
    def n_omega(self) -> int:
        return self.dim * self.dmp.n_basis

    @property
    def n_params(self) -> int:
        return self.n_omega + (self.dim if self.learn_goal else 0)

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``omega`` (..., dim, n_basis) and ``goal`` (..., dim) of ``theta`` (..., n_params)."""
        theta = np.asarray(theta, dtype=float)
        lead = theta.shape[:-1]
        omega = theta[..., : self.n_omega].reshape(*lead, self.dim, self.dmp.n_basis)
        if self.learn_goal:
            goal = theta[..., self.n_omega :]
        else:
            goal = np.broadcast_to(self.goal, (*lead, self.dim))
        return omega, goal

    def join(self, omega: np.ndarray, goal: np.ndarray | None = None) -> np.ndarray:
        """``theta`` (..., n_params) from ``omega`` (..., dim, n_basis) and ``goal`` (..., dim)."""
        omega = np.asarray(omega, dtype=float)
        flat = omega.reshape(*omega.shape[:-2], self.n_omega)
        if not self.learn_goal:
            return flat
        goal = self.goal if goal is None else np.asarray(goal, dtype=float)
        return np.concatenate([flat, np.broadcast_to(goal, (*flat.shape[:-1], self.dim))], -1)

    # -- rollouts and costs ---------------------------------------------------------------------
    def rollout(self, theta: np.ndarray) -> Rollout:
        """Noise-free rollouts of a batch ``theta`` (n, n_params): arrays (n, n_steps, dim)."""
        omega, goal = self.split(np.atleast_2d(theta))
        return self.dmp.rollout(omega, goal, self.x0, scale=self.scale)

    def control_cost(self, theta: np.ndarray) -> np.ndarray:
        """``N * 1/2 omega^T R omega`` per parameter vector: shape (n,) for ``theta`` (n, P)."""
        omega, _ = self.split(np.atleast_2d(theta))
        c2 = self.dmp.centers**2
        a2 = 0.5 * self.control_weight * self.scale**2
        return self.dmp.n_steps * np.einsum("ndj,j,d->n", omega**2, c2, a2)

    def costs(self, theta: np.ndarray, rollout: Rollout | None = None) -> np.ndarray:
        """``J(theta)`` of each parameter vector, shape (n,) for ``theta`` (n, n_params)."""
        theta = np.atleast_2d(theta)
        r = self.rollout(theta) if rollout is None else rollout
        return self.cost(r).sum(axis=1) + self.control_cost(theta)

    # -- constraints and scales -----------------------------------------------------------------
    def constraints(self) -> tuple[np.ndarray, np.ndarray]:
        """The linear equalities every learner keeps: ``A theta = b``.

        Returns
        -------
        A : ndarray, shape (n_c, n_params)
            With ``fix_start``, row ``d`` is ``h(s_0)`` on the weights of dimension ``d``;
            otherwise no rows.
        b : ndarray, shape (n_c,)
        """
        if not self.fix_start:
            return np.zeros((0, self.n_params)), np.zeros(0)
        B, h0 = self.dmp.n_basis, self.dmp.basis[0]
        A = np.zeros((self.dim, self.n_params))
        for d in range(self.dim):
            A[d, d * B : (d + 1) * B] = h0
        return A, A @ self.theta0

    def exploration(self, sigma: float, goal_sigma: float = 0.0) -> np.ndarray:
        """Per-parameter standard deviations of PI2's exploration, shape (n_params,).

        ``sigma / (|a_d| c_j)`` on ``omega`` (:func:`rcmskill.learning.pi2.shape_noise`:
        ``h_t^T eps`` is then 0.1-0.8 times ``sigma`` metres of forcing term, smaller later in
        the movement), ``goal_sigma`` on ``g``.
        """
        sd = sigma / (np.abs(self.scale)[:, None] * self.dmp.centers[None, :])
        out = sd.ravel()
        if self.learn_goal:
            out = np.concatenate([out, np.full(self.dim, float(goal_sigma))])
        return out

    def null_space_projector(self, metric: np.ndarray | None = None) -> np.ndarray:
        """The projection onto ``A theta = 0`` in the metric ``diag(metric)^-1``, (P, P).

        ``P = I - W A^T (A W A^T)^-1 A`` with ``W = diag(metric)`` (default: the squared
        exploration scales, the metric in which PI2 holds the start): a perturbation ``eps``
        becomes ``P eps``, which keeps every constraint.
        """
        A, _ = self.constraints()
        n = self.n_params
        if len(A) == 0:
            return np.eye(n)
        W = self.exploration(1.0, 1.0) ** 2 if metric is None else np.asarray(metric, float)
        WA = W[:, None] * A.T
        return np.eye(n) - WA @ np.linalg.solve(A @ WA, A)

    def path_affine(self) -> tuple[np.ndarray, np.ndarray]:
        """The noise-free path as an affine map of ``theta``.

        Returns
        -------
        base : ndarray, shape (n_steps, dim)
            The path of ``theta = 0``.
        jacobian : ndarray, shape (n_params, n_steps, dim)
            ``X(theta) = base + tensordot(theta, jacobian, 1)`` exactly (superposition: eq. 1
            is linear in omega and g for a fixed start and forcing factor).
        """
        if "affine" not in self._cache:
            # theta = 0 (which, with the goal not learned, still goes to the fixed goal), then
            # each unit vector: the differences are the columns of the affine map
            eye = np.vstack([np.zeros(self.n_params), np.eye(self.n_params)])
            X = self.rollout(eye).X
            self._cache["affine"] = (X[0], X[1:] - X[0])
        base, jac = self._cache["affine"]
        return base.copy(), jac.copy()
