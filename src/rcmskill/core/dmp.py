"""The dynamic movement primitive of eq. (1), batched over rollouts.

.. math::

    \\ddot X_t = K_p (g - X_t) - K_v \\dot X_t + F(s_t), \\qquad
    \\dot s = -\\alpha_s s, \\qquad
    F(s_t) = h(s_t)^T \\omega \\, a

with ``h_i(s) = psi_i(s) s / sum_j psi_j(s)``, ``psi_i(s) = exp(-(s - c_i)^2 / (2 sigma_i))``
and ``a`` the paper's ``(g - X_0)`` read per dimension (see :meth:`DMP.scale`).

Time is counted in samples (``dt = 1``, docs/method.md): with ``K_p = 1`` and
``K_v = sqrt(2 K_p)`` the spring-damper settles in about ten samples and
``alpha_s = 0.01`` lets the phase fall to ``e^-10`` by sample 1000.

The transformation system is integrated by explicit Euler,

``X_{t+1} = X_t + dt V_t``, ``V_{t+1} = V_t + dt A_t``, ``A_t`` from eq. (1),

and because it is linear with a forcing term that does not depend on the
state, a DMP precomputes its responses to each basis function, the goal and the start once
(:func:`integrate`, the recursion over time vectorised over those) and rolls out any batch by
superposition, one matrix product.
"""

from __future__ import annotations

import enum
import numbers
from dataclasses import dataclass

import numpy as np

from ._settings import check, integer, optional, positive, setting
from .paper import N_STEPS

__all__ = ["DMP", "DMPSettings", "Rollout", "Scaling", "integrate"]


def _flush_subnormals(M: np.ndarray) -> np.ndarray:
    """Set the subnormal entries of ``M`` (``0 < |m| < 2.2e-308``) to zero, in place.

    For the constant operands of the matrix products of a rollout and of an update: an
    entry that underflowed (a far basis function, ``exp`` of less than -708) costs the FPU a
    microcode assist at every multiplication, which made those products twice as slow,
    while it adds to a product less than 2.2e-308 times the other factor: nothing, to any
    result that is not itself of that order.

    Parameters
    ----------
    M : ndarray of float

    Returns
    -------
    M : ndarray
        The same array.
    """
    M[np.abs(M) < np.finfo(M.dtype).tiny] = 0.0
    return M


@dataclass(frozen=True)
class Rollout:
    """Positions, velocities and accelerations of a batch of rollouts.

    Attributes
    ----------
    X, V, A : ndarray, shape (n_rollouts, n_steps, dim)
        Position (m), velocity (m/sample) and acceleration (m/sample^2).
    """

    X: np.ndarray
    V: np.ndarray
    A: np.ndarray


def integrate(
    x0: np.ndarray,
    u: np.ndarray,
    *,
    k_p: float,
    k_v: float,
    dt: float,
    v0: np.ndarray | None = None,
) -> Rollout:
    """Explicit-Euler rollouts of ``A = u_t - k_p X - k_v V``, vectorised.

    Eq. (1) is this system with ``u_t = k_p g + F_t``; the ``tracking`` reading
    of eq. (2) (:mod:`rcmskill.core.attractors`) is it with ``u_t = k_p xhat_t``
    (the default ``eq2`` reading, with a gain per component, runs its own loop).

    Parameters
    ----------
    x0 : ndarray, shape (n_rollouts, dim)
        Start positions.
    u : ndarray, shape (n_rollouts, n_steps, dim)
        Input at every step.
    k_p, k_v : float
        Stiffness and damping, per sample^2 and per sample.
    dt : float
        Step, in samples.
    v0 : ndarray, shape (n_rollouts, dim), optional
        Start velocities; zero by default.

    Returns
    -------
    Rollout
        ``X``, ``V``, ``A`` of shape (n_rollouts, n_steps, dim), equal to the
        plain Euler loop up to rounding.
    """
    x0 = np.asarray(x0, dtype=float)
    # work time-major, (n_steps, n_rollouts, dim): the forcing term arrives that way
    ut = np.moveaxis(np.asarray(u, dtype=float), 1, 0)
    n_steps = ut.shape[0]
    v0 = np.zeros_like(x0) if v0 is None else np.asarray(v0, dtype=float)
    X = np.empty(ut.shape)
    X[0] = x0
    if n_steps > 1:
        X[1] = x0 + dt * v0
    # x_{t+2} = (2 - dt k_v) x_{t+1} - (1 - dt k_v + dt^2 k_p) x_t + dt^2 u_t, the Euler
    # recursion in position alone: a loop over time, vectorised over rollouts and dimensions
    c1, c2, c0 = 2.0 - dt * k_v, -(1.0 - dt * k_v + dt * dt * k_p), dt * dt
    for t in range(n_steps - 2):
        np.multiply(X[t + 1], c1, out=X[t + 2])
        X[t + 2] += c2 * X[t]
        X[t + 2] += c0 * ut[t]
    V = np.empty_like(X)
    np.subtract(X[1:], X[:-1], out=V[:-1])
    V[:-1] /= dt
    A = ut - k_p * X
    if n_steps > 1:
        A[:-1] -= k_v * V[:-1]
        V[-1] = V[-2] + dt * A[-2]
    else:
        V[-1] = v0
    A[-1] -= k_v * V[-1]
    X, V, A = (np.moveaxis(Y, 0, 1) for Y in (X, V, A))
    return Rollout(X, V, A)


class Scaling(enum.StrEnum):
    """How eq. (1)'s factor ``(g - X_0)`` enters the forcing term."""

    #: ``a = 1``: the forcing term in metres (the default: the factor is ill-posed where a
    #: component of ``g - X_0`` is near zero, docs/method.md).
    none = "none"
    #: ``a = g - X_0`` per dimension, each component at least ``scale_floor`` in magnitude.
    goal = "goal"


@dataclass
class DMPSettings:
    """The DMP of eq. (1) (:class:`DMP`): its defaults, and the ``dmp`` section of the config.

    Attributes
    ----------
    n_basis : int
        Basis functions ``N`` of ``h(s)``.
    width : float
        Standard deviation of each basis function in phase, in units of the phase spacing
        of the centres at its centre: ``sigma_i = (width * alpha_s * spacing * c_i)^2`` (a
        variance, as in eq. (1)), ``spacing`` the centres' spacing in samples. The phase
        falls exponentially, so a kernel decays before its centre but not after it: it
        keeps ``exp(-1 / (2 (width * alpha_s * spacing)^2))`` of its peak to the end of the
        movement (0.35 at the defaults; about 5e-8 at ``width=0.5``), and the normalised
        activations of the first 15 kernels still hold 40 % at the last sample. The
        basis is therefore not local in time; the default was tuned on seeds 0-3.
    alpha_s : float
        Decay of the canonical system per sample (the phase falls to ``e^-10`` by sample 1000).
    k_p : float
        Stiffness ``K_p`` per sample^2, the same on every axis (the paper's diag(1, ..., 1)).
    k_v : float or None
        Damping ``K_v`` per sample; None for ``sqrt(2 k_p)``.
    dt : float
        Integration step, in samples.
    scaling : Scaling
        How the factor ``(g - X_0)`` enters (:class:`Scaling`).
    scale_floor : float
        Floor of ``|g_d - X_0,d|`` (m) for ``scaling="goal"``.
    """

    n_basis: int = setting(30, rule=integer(1, 10_000))
    width: float = setting(2.0, rule=positive)
    alpha_s: float = setting(0.01, rule=positive)
    k_p: float = setting(1.0, rule=positive)
    k_v: float | None = setting(None, rule=optional(positive))
    dt: float = setting(1.0, rule=positive)
    scaling: Scaling = Scaling.none
    scale_floor: float = setting(0.01, rule=positive)


_D = DMPSettings


class DMP:
    """Discrete DMP of eq. (1) with normalised Gaussian basis functions in the phase.

    ``DMP()`` has the paper's ``alpha_s = 0.01``, ``K_p = 1``, ``K_v = sqrt(2)`` with ``dt =
    1``, and the project's choices where the paper gives none: 30 basis functions of width 2
    over 1000 samples (the defaults of :class:`DMPSettings`).

    Parameters
    ----------
    n_basis : int
        Number of basis functions ``N`` of ``h(s)``.
    n_steps : int
        Samples per movement (>= 3).
    alpha_s, k_p, k_v, dt, width, scaling, scale_floor
        As in :class:`DMPSettings`; ``scaling`` a :class:`Scaling` or its name.

    Raises
    ------
    ValueError
        For a setting out of range (named), or an explicit Euler step that is unstable.

    Examples
    --------
    >>> dmp = DMP()
    >>> omega = dmp.imitate(demos)            # demos (n_demos, 1000, 3)
    >>> X = dmp.rollout(omega, goal, x0).X    # (1, 1000, 3)
    """

    def __init__(
        self,
        n_basis: int = _D.n_basis,
        n_steps: int = N_STEPS,
        *,
        alpha_s: float = _D.alpha_s,
        k_p: float = _D.k_p,
        k_v: float | None = _D.k_v,
        dt: float = _D.dt,
        width: float = _D.width,
        scaling: Scaling | str = _D.scaling,
        scale_floor: float = _D.scale_floor,
    ) -> None:
        s = check(DMPSettings(n_basis, width, alpha_s, k_p, k_v, dt, scaling, scale_floor), "DMP: ")
        if not (isinstance(n_steps, numbers.Integral) and n_steps >= 3):
            raise ValueError(f"DMP: n_steps={n_steps!r} is invalid: it must be an integer >= 3")
        k_v = float(np.sqrt(2.0 * s.k_p)) if s.k_v is None else float(s.k_v)
        dt, k_p = float(s.dt), float(s.k_p)
        # explicit Euler is stable iff z^2 + a1 z + a2 has both roots inside the unit
        # circle (Jury): |a2| < 1 and 1 - a1 + a2 > 0 (1 + a1 + a2 = dt^2 k_p > 0)
        a2 = 1.0 - dt * k_v + dt * dt * k_p
        if not (abs(a2) < 1.0 and 4.0 - 2.0 * dt * k_v + dt * dt * k_p > 0.0):
            raise ValueError(
                f"DMP: explicit Euler is unstable for dt={dt}, k_p={k_p}, k_v={k_v}; lower dt"
            )
        self.n_basis, self.n_steps = int(s.n_basis), int(n_steps)
        self.alpha_s, self.k_p, self.k_v, self.dt = float(s.alpha_s), k_p, k_v, dt
        self.scaling, self.scale_floor = s.scaling, float(s.scale_floor)
        self.width = float(s.width)
        width = self.width
        t = dt * np.arange(self.n_steps)
        #: Phase s_t, shape (n_steps,): the canonical system solved exactly.
        self.phase = np.exp(-self.alpha_s * t)
        t_c = np.linspace(0.0, t[-1], self.n_basis)
        spacing = t_c[1] - t_c[0] if self.n_basis > 1 else t[-1]
        #: Centres c_i in phase, shape (n_basis,).
        self.centers = np.exp(-self.alpha_s * t_c)
        #: Variances sigma_i in phase, shape (n_basis,).
        self.widths = (width * spacing * self.alpha_s * self.centers) ** 2
        if not (np.all(self.widths > 0) and np.all(np.isfinite(self.widths))):
            raise ValueError(
                f"DMP: alpha_s={self.alpha_s!r} is too large for {self.n_steps} steps of "
                f"dt={dt}: the phase exp(-alpha_s t) underflows to 0 before the movement ends "
                f"(the last centre is {self.centers[-1]:.3g}), and the basis functions vanish; "
                f"keep alpha_s * dt * n_steps below about 700"
            )
        #: Basis h(s_t), shape (n_steps, n_basis).
        self.basis = self.basis_at(self.phase)
        # Eq. (1) is linear in (X_0, V_0, K_p g, omega a): precompute the Euler responses
        # to a unit start, a unit start velocity, a unit constant input and each basis
        # function, so that a batch rollout is one matrix product (superposition is exact).
        n, b = self.n_steps, self.n_basis
        u = np.zeros((b + 3, n, 1))
        u[:b, :, 0] = self.basis.T
        u[b] = 1.0
        x0 = np.zeros((b + 3, 1))
        x0[b + 1] = 1.0
        v0 = np.zeros((b + 3, 1))
        v0[b + 2] = 1.0
        r = integrate(x0, u, k_p=self.k_p, k_v=self.k_v, dt=self.dt, v0=v0)
        # rows: basis functions, then const, x0, v0; columns: X at every step, then V and A
        # at the last step (the others follow from X by the Euler recursion itself)
        self._response = _flush_subnormals(
            np.ascontiguousarray(
                np.concatenate([r.X[..., 0], r.V[:, -1:, 0], r.A[:, -1:, 0]], axis=1)
            )
        )

    @classmethod
    def from_settings(cls, settings: DMPSettings, n_steps: int = N_STEPS) -> DMP:
        """The DMP of a :class:`DMPSettings` for movements of ``n_steps`` samples."""
        cfg = settings
        return cls(
            cfg.n_basis,
            n_steps,
            alpha_s=cfg.alpha_s,
            k_p=cfg.k_p,
            k_v=cfg.k_v,
            dt=cfg.dt,
            width=cfg.width,
            scaling=cfg.scaling,
            scale_floor=cfg.scale_floor,
        )

    def settings(self) -> dict:
        """The constructor's arguments, as plain numbers: ``DMP(**dmp.settings())`` rebuilds it."""
        return {
            "n_basis": self.n_basis,
            "n_steps": self.n_steps,
            "alpha_s": self.alpha_s,
            "k_p": self.k_p,
            "k_v": self.k_v,
            "dt": self.dt,
            "width": self.width,
            "scaling": str(self.scaling),
            "scale_floor": self.scale_floor,
        }

    def basis_at(self, s: np.ndarray) -> np.ndarray:
        """The normalised basis ``h(s)`` of eq. (1).

        Parameters
        ----------
        s : ndarray, shape (n,)
            Phase values.

        Returns
        -------
        h : ndarray, shape (n, n_basis)
            ``psi_i(s) s / sum_j psi_j(s)``, normalised in the log domain so
            that no phase underflows every kernel.
        """
        s = np.asarray(s, dtype=float)[:, None]
        log_psi = -((s - self.centers) ** 2) / (2.0 * self.widths)
        log_psi -= log_psi.max(axis=1, keepdims=True)
        psi = np.exp(log_psi)
        return s * psi / psi.sum(axis=1, keepdims=True)

    def activations(self) -> np.ndarray:
        """Normalised kernel activations ``psi_i / sum_j psi_j``, shape (n_steps, n_basis)."""
        return self.basis / self.phase[:, None]

    def scale(self, x0: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The factor ``a`` that stands for ``(g - X_0)`` in eq. (1).

        Parameters
        ----------
        x0, goal : ndarray, shape (..., dim)

        Returns
        -------
        a : ndarray, shape (..., dim)
            Ones for ``scaling="none"``; otherwise ``g - X_0`` with components
            of magnitude below ``scale_floor`` replaced by ``scale_floor``.
        """
        d = np.asarray(goal, dtype=float) - np.asarray(x0, dtype=float)
        if self.scaling == "none":
            return np.ones_like(d)
        return np.where(np.abs(d) >= self.scale_floor, d, self.scale_floor)

    def forcing(self, omega: np.ndarray, scale: np.ndarray) -> np.ndarray:
        """Forcing term ``F_t = h_t^T omega a`` of eq. (1).

        Parameters
        ----------
        omega : ndarray, shape (n_rollouts, dim, n_basis)
        scale : ndarray, shape (n_rollouts, dim)

        Returns
        -------
        F : ndarray, shape (n_rollouts, n_steps, dim)
        """
        n, dim, _ = omega.shape
        F = (self.basis @ omega.reshape(n * dim, self.n_basis).T).reshape(-1, n, dim)
        return np.moveaxis(F * scale, 0, 1)  # a view of time-major data

    def rollout(
        self,
        omega: np.ndarray,
        goal: np.ndarray,
        x0: np.ndarray,
        *,
        scale: np.ndarray | None = None,
        v0: np.ndarray | None = None,
    ) -> Rollout:
        """Roll out a batch of DMPs in one call (no loop over rollouts).

        Parameters
        ----------
        omega : ndarray, shape (n_rollouts, dim, n_basis) or (dim, n_basis)
            Shape parameters.
        goal : ndarray, shape (n_rollouts, dim) or (dim,)
            Goals ``g``.
        x0 : ndarray, shape (n_rollouts, dim) or (dim,)
            Starts ``X_0``.
        scale : ndarray, shape (n_rollouts, dim) or (dim,), optional
            The factor ``a``; default :meth:`scale` of ``x0`` and ``goal``. PI2
            passes the nominal one so that perturbing ``g`` moves the attractor
            only.
        v0 : ndarray, shape (n_rollouts, dim) or (dim,), optional
            Start velocities, zero by default.

        Returns
        -------
        Rollout
            Arrays of shape (n_rollouts, n_steps, dim); a single ``omega`` of
            shape (dim, n_basis) gives n_rollouts = 1. They are views of arrays laid
            out (dim, n_rollouts, n_steps): each coordinate ``X[..., d]`` is one
            contiguous (n_rollouts, n_steps) block.
        """
        omega = np.asarray(omega, dtype=float)
        if omega.ndim == 2:
            omega = omega[None]
        if omega.ndim != 3 or omega.shape[2] != self.n_basis:
            raise ValueError(
                f"omega must have shape (n_rollouts, dim, {self.n_basis}), got {omega.shape}"
            )
        n, dim = omega.shape[:2]
        # goal, x0, scale and v0 of shape (dim,) or (n_rollouts, dim), broadcast where used
        goal = np.asarray(goal, dtype=float)
        x0 = np.asarray(x0, dtype=float)
        a = self.scale(x0, goal) if scale is None else np.asarray(scale, dtype=float)
        b, N = self.n_basis, self.n_steps
        coef = np.empty((b + 3, n, dim))
        coef[:b] = (omega * a[..., None]).transpose(2, 0, 1)
        coef[b] = self.k_p * goal
        coef[b + 1] = x0
        coef[b + 2] = 0.0 if v0 is None else v0
        # one matrix product, row (k, d) coordinate d of rollout k: X at every step, V and A
        # at the last
        Y = (coef.reshape(b + 3, n * dim).T @ self._response).reshape(n, dim, N + 2)
        # X contiguous and laid out (axis, rollout, time): numpy runs some 2.5 times faster
        # over contiguous operands than over strided ones (the costs' passes over X and A),
        # and each coordinate X[..., d] is one block
        X = np.empty((dim, n, N))
        X[...] = Y[:, :, :N].transpose(1, 0, 2)
        # the forward differences of the Euler recursion, X_{t+1} = X_t + dt V_t and
        # V_{t+1} = V_t + dt A_t, each one subtraction over the flat buffer: the entry at the
        # end of every row straddles two rows and is replaced by the last step's value
        V = np.empty_like(X)
        np.subtract(X.ravel()[1:], X.ravel()[:-1], out=V.ravel()[:-1])
        if self.dt != 1.0:
            V /= self.dt
        V[..., -1] = Y[:, :, N].T
        A = np.empty_like(X)
        np.subtract(V.ravel()[1:], V.ravel()[:-1], out=A.ravel()[:-1])
        if self.dt != 1.0:
            A /= self.dt
        A[..., -1] = Y[:, :, N + 1].T
        return Rollout(*(Z.transpose(1, 2, 0) for Z in (X, V, A)))

    def forcing_targets(self, X: np.ndarray, goal: np.ndarray | None = None) -> np.ndarray:
        """The forcing term each demonstration needs, read off it.

        ``F_t = A_t - K_p (g - X_t) + K_v V_t`` with ``V``, ``A`` the forward
        differences that the Euler recursion uses, so a DMP driven by these
        targets (and starting with the demonstration's first velocity)
        reproduces the demonstration exactly.

        Parameters
        ----------
        X : ndarray, shape (n_demos, n_steps, dim)
        goal : ndarray, shape (n_demos, dim), optional
            Default: each demonstration's last sample.

        Returns
        -------
        F : ndarray, shape (n_demos, n_steps, dim)
        """
        X = self._check_paths(X)
        goal = X[:, -1] if goal is None else np.broadcast_to(goal, (X.shape[0], X.shape[2]))
        V = np.zeros_like(X)
        V[:, :-1] = np.diff(X, axis=1) / self.dt
        V[:, -1] = V[:, -2]
        A = np.zeros_like(X)
        A[:, :-2] = np.diff(V[:, :-1], axis=1) / self.dt
        return A - self.k_p * (goal[:, None, :] - X) + self.k_v * V

    def fit_forcing(self, F: np.ndarray, scale: np.ndarray, ridge: float = 1e-10) -> np.ndarray:
        """Least-squares ``omega`` so that ``h_t^T omega a`` matches forcing samples.

        Parameters
        ----------
        F : ndarray, shape (n_demos, n_steps, dim) or (n_steps, dim)
            Forcing samples (from demonstrations, or a GMR mean).
        scale : ndarray, shape (n_demos, dim) or (dim,)
            The factor ``a`` of each set of samples.
        ridge : float
            Tikhonov weight on the column-normalised problem.

        Returns
        -------
        omega : ndarray, shape (dim, n_basis)
        """
        F = np.asarray(F, dtype=float)
        if F.ndim == 2:
            F = F[None]
        if F.shape[1] != self.n_steps:
            raise ValueError(f"F must have {self.n_steps} steps, got shape {F.shape}")
        a = np.broadcast_to(np.asarray(scale, dtype=float), (F.shape[0], F.shape[2]))
        H = self.basis / self.centers  # columns of comparable size: better conditioned
        omega = np.empty((F.shape[2], self.n_basis))
        for d in range(F.shape[2]):  # dim is 3: a loop over axes, not over rollouts
            Hd = (a[:, d, None, None] * H).reshape(-1, self.n_basis)
            lhs = Hd.T @ Hd + ridge * np.trace(Hd.T @ Hd) / self.n_basis * np.eye(self.n_basis)
            omega[d] = np.linalg.solve(lhs, Hd.T @ F[:, :, d].ravel()) / self.centers
        return omega

    def imitate(self, X: np.ndarray, goal: np.ndarray | None = None) -> np.ndarray:
        """Learn ``omega`` from demonstrations (pooled least squares).

        Parameters
        ----------
        X : ndarray, shape (n_demos, n_steps, dim) or (n_steps, dim)
        goal : ndarray, shape (n_demos, dim) or (dim,), optional
            Default: each demonstration's last sample.

        Returns
        -------
        omega : ndarray, shape (dim, n_basis)
        """
        X = self._check_paths(X)
        goal = X[:, -1] if goal is None else np.broadcast_to(goal, (X.shape[0], X.shape[2]))
        F = self.forcing_targets(X, goal)
        return self.fit_forcing(F, self.scale(X[:, 0], goal))

    def _check_paths(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        if X.ndim == 2:
            X = X[None]
        if X.ndim != 3 or X.shape[1] != self.n_steps:
            raise ValueError(
                f"paths must have shape (n, {self.n_steps}, dim) or ({self.n_steps}, dim), "
                f"got {X.shape}"
            )
        if not np.all(np.isfinite(X)):
            raise ValueError("paths hold NaN or inf")
        return X
