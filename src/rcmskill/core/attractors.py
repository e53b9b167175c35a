"""The mixture of attractors of eq. (2), for reproductions from random starts (Fig. 3).

.. math::

    \\ddot X = \\sum_{k=1}^K h_k(t) \\left( K_k^p (\\mu_k^X - X) - K_k^v \\dot X + F(t) \\right)

A K-component GMM on the demonstrations' pooled ``(t, X_t)`` gives the activations ``h_k(t)`` of
eq. (9) and the components' spatial means ``mu_k^X``. Two readings:

``"eq2"`` (the default, eq. (2) as written)
    Each component has its own stiffness from the demonstrations' spread *at a given time*, the
    conditional covariance of eq. (8),
    ``hat Sigma_XX,k = Sigma_XX,k - Sigma_Xt,k Sigma_tt,k^{-1} Sigma_tX,k`` (stiff where they
    agree, as in Calinon's minimal-intervention reading): ``K_k^p = kappa hat Sigma_XX,k^{-1}``
    with every eigenvalue capped at ``k_max``, and critical damping ``K_k^v = 2 (K_k^p)^{1/2}``.
    The marginal ``Sigma_XX,k`` (the project's first choice) also holds the movement itself
    over the component's time window: it is wide along the path, so the field was soft along it,
    and the forcing term's regression error became a timing error of the passage (seeds 101 and
    105 missed the RCM by 3.45 and 1.34 mm; docs/method.md). The forcing term ``F(t)`` is
    kept: the one each demonstration needs under this field, read off it
    (``F_t = Xdd_t - sum_k h_k (K_k^p (mu_k - X_t) - K_k^v Xd_t)``, with the Euler-consistent
    differences of :meth:`rcmskill.core.dmp.DMP.forcing_targets`), pooled and regressed on ``t`` by
    a second GMM/GMR (eqs. 3-10).
``"tracking"`` (the project's first reading, kept as an option)
    Every component's gains are one isotropic ``k_p`` (``K_k^v = sqrt(2 k_p)``), ``mu_k^X`` is
    replaced by the component's conditional mean of eq. (8), and ``F`` is dropped: eq. (2) is
    then a PD tracker of the GMR position mean ``xhat(t)``. It passes the RCM by construction,
    wherever it starts, once it has joined ``xhat``.

Both are integrated by explicit Euler, one step per sample (``X_{t+1} = X_t + V_t``,
``V_{t+1} = V_t + A_t``), vectorised over the starts.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ._settings import between, check, positive, setting
from .dmp import Rollout
from .gmr import GMMSettings, MixtureFit, fit_gmm

__all__ = [
    "AttractorSettings",
    "Attractors",
    "Reading",
    "Stiffness",
    "fit_attractors",
    "fit_position",
]


class Stiffness(enum.StrEnum):
    """Which covariance of a component ``eq2``'s stiffness inverts (module docstring)."""

    #: ``hat Sigma_XX,k`` of eq. (8): the demonstrations' spread at a given time.
    conditional = "conditional"
    #: ``Sigma_XX,k``: also the movement along the component's time window (the project's first
    #: rule, kept to show why it missed the RCM on two unseen seeds).
    marginal = "marginal"


class Reading(enum.StrEnum):
    """The readings of eq. (2) (module docstring)."""

    #: Per-component stiffness from the spatial covariance, the forcing term kept.
    eq2 = "eq2"
    #: One isotropic gain, the forcing term dropped: a PD tracker of the GMR position mean.
    tracking = "tracking"


@dataclass
class AttractorSettings:
    """The gains of eq. (2) (:func:`fit_attractors`); the paper gives none.

    Attributes
    ----------
    stiffness_scale : float
        ``kappa`` of ``eq2``: ``K_k^p = kappa hat Sigma_XX,k^-1`` (m^2 / sample^2), chosen on the
        tuning seeds 0-3 (lower scales left F to carry the motion and some seeds missed the RCM).
    k_max : float
        Cap on every eigenvalue of ``K_k^p`` per sample^2 (``eq2``), in (0, 1).
    k_p : float
        The one isotropic gain of ``tracking`` per sample^2, in (0, 1): 1e-3 joins the
        regression in about 150 samples.
    stiffness : Stiffness
        The covariance ``eq2``'s stiffness inverts: ``conditional`` (eq. 8's, the default) or
        ``marginal``.
    """

    stiffness_scale: float = setting(5e-8, rule=positive)
    k_max: float = setting(0.05, rule=between(0.0, 1.0, open_lo=True, open_hi=True))
    k_p: float = setting(1e-3, rule=between(0.0, 1.0, open_lo=True, open_hi=True))
    stiffness: Stiffness = Stiffness.conditional


def _psd_power(S: np.ndarray, power: float, cap: float | None = None, scale: float = 1.0):
    """``scale * S^power`` per matrix of ``S`` (..., d, d), eigenvalues capped at ``cap``."""
    w, V = np.linalg.eigh(S)
    w = scale * np.maximum(w, 1e-300) ** power
    if cap is not None:
        w = np.minimum(w, cap)
    return (V * w[..., None, :]) @ np.swapaxes(V, -1, -2)


@dataclass(frozen=True)
class Attractors:
    """A fitted mixture of attractors (eq. 2).

    Attributes
    ----------
    reading : {"eq2", "tracking"}
    position : MixtureFit
        The GMM on ``(t, X)``.
    h : ndarray, shape (n_steps, K)
        Activations ``h_k(t)`` of eq. (9) along the movement.
    stiffness, damping : ndarray, shape (K, dim, dim)
        ``K_k^p`` (per sample^2) and ``K_k^v`` (per sample).
    targets : ndarray, shape (n_steps, K, dim)
        The attractor point of each component along the movement: ``mu_k^X`` (constant in
        time) for ``eq2``, the conditional mean of eq. (8) for ``tracking``.
    forcing : ndarray, shape (n_steps, dim)
        ``F(t)`` (zero for ``tracking``).
    forcing_fit : MixtureFit or None
        The GMM on ``(t, F)`` (``eq2``).
    """

    reading: str
    position: MixtureFit
    h: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    targets: np.ndarray
    forcing: np.ndarray
    forcing_fit: MixtureFit | None

    @property
    def n_steps(self) -> int:
        return len(self.h)

    def field(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The time-varying linear field ``A = b_t - K_t X - D_t V``.

        Returns
        -------
        K, D : ndarray, shape (n_steps, dim, dim)
            ``sum_k h_k K_k^p`` and ``sum_k h_k K_k^v``.
        b : ndarray, shape (n_steps, dim)
            ``sum_k h_k (K_k^p target_k + F)`` (``sum_k h_k = 1``).
        """
        K = np.einsum("tk,kij->tij", self.h, self.stiffness)
        D = np.einsum("tk,kij->tij", self.h, self.damping)
        b = np.einsum("tk,kij,tkj->ti", self.h, self.stiffness, self.targets) + self.forcing
        return K, D, b

    def reproduce(self, x0: np.ndarray) -> Rollout:
        """Reproductions from starts at rest.

        Parameters
        ----------
        x0 : ndarray, shape (n, dim)

        Returns
        -------
        Rollout
            Arrays of shape (n, n_steps, dim).
        """
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        if x0.shape[1] != self.targets.shape[2] or not np.all(np.isfinite(x0)):
            raise ValueError(
                f"x0 must be finite, shape (n, {self.targets.shape[2]}), got {x0.shape}"
            )
        K, D, b = self.field()
        n, N = len(x0), self.n_steps
        X = np.empty((N, n, x0.shape[1]))
        V, A = np.empty_like(X), np.empty_like(X)
        X[0], V[0] = x0, 0.0
        for t in range(N):  # the field changes every step: a loop over time, not over starts
            A[t] = b[t] - X[t] @ K[t].T - V[t] @ D[t].T
            if t + 1 < N:
                X[t + 1] = X[t] + V[t]
                V[t + 1] = V[t] + A[t]
        return Rollout(*(np.ascontiguousarray(np.moveaxis(Y, 0, 1)) for Y in (X, V, A)))


def _differences(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Velocities and accelerations of paths (n, N, d) as the Euler recursion reads them."""
    V = np.zeros_like(X)
    V[:, :-1] = np.diff(X, axis=1)
    V[:, -1] = V[:, -2]
    A = np.zeros_like(X)
    A[:, :-2] = np.diff(V[:, :-1], axis=1)
    return V, A


def fit_position(
    demos: np.ndarray, gmm: GMMSettings | None = None, *, seed: int | np.random.Generator = 0
) -> MixtureFit:
    """The GMM of eq. (2) on the demonstrations' pooled ``(t, X_t)``, time in samples."""
    gmm = GMMSettings() if gmm is None else gmm
    n, N, dim = demos.shape
    em = {"tol": gmm.tol, "max_iter": gmm.max_iter, "reg_covar": gmm.reg_covar, "init": gmm.init}
    t = np.broadcast_to(np.arange(N, dtype=float), (n, N)).reshape(-1, 1)
    return fit_gmm(np.hstack([t, demos.reshape(-1, dim)]), gmm.n_components, seed=seed, **em)


def fit_attractors(
    demos: np.ndarray,
    *,
    reading: Reading | str = Reading.eq2,
    settings: AttractorSettings | None = None,
    gmm: GMMSettings | None = None,
    seed: int | np.random.Generator = 0,
    position: MixtureFit | None = None,
) -> Attractors:
    """Fit eq. (2) to demonstrations.

    Parameters
    ----------
    demos : ndarray, shape (n_demos, n_steps, dim)
        Time-normalised demonstrations (time in samples).
    reading : Reading or {"eq2", "tracking"}
    settings : AttractorSettings, optional
        ``stiffness_scale`` (``kappa``, m^2/sample^2) and ``k_max`` (per sample^2) of ``eq2``;
        ``k_p`` of ``tracking``; default the project's.
    gmm : GMMSettings, optional
        EM settings of both GMMs (``n_components`` is the paper's K); default the paper's.
    seed : numpy.random.Generator
        Seeds both EM initialisations, in turn (the position GMM's only when ``position`` is
        not given).
    position : MixtureFit, optional
        The position GMM (:func:`fit_position`), shared by the readings.

    Returns
    -------
    Attractors
    """
    demos = np.asarray(demos, dtype=float)
    if demos.ndim != 3 or demos.shape[1] < 3:
        raise ValueError(f"demos must have shape (n_demos, n_steps >= 3, dim), got {demos.shape}")
    if reading not in tuple(Reading):
        raise ValueError(f"reading={reading!r} is invalid: it must be one of {list(Reading)}")
    settings = check(AttractorSettings() if settings is None else settings, "eq. (2): ")
    gmm = GMMSettings() if gmm is None else gmm
    n, N, dim = demos.shape
    em = {"tol": gmm.tol, "max_iter": gmm.max_iter, "reg_covar": gmm.reg_covar, "init": gmm.init}
    t = np.broadcast_to(np.arange(N, dtype=float), (n, N)).reshape(-1, 1)
    if position is None:
        position = fit_position(demos, gmm, seed=seed)
    reg = position.gmr([0])
    h = reg.activations(t[:N])
    K = len(position.priors)
    if reading == "tracking":
        k_p = float(settings.k_p)
        stiffness = np.broadcast_to(k_p * np.eye(dim), (K, dim, dim)).copy()
        damping = np.broadcast_to(np.sqrt(2.0 * k_p) * np.eye(dim), (K, dim, dim)).copy()
        targets = np.moveaxis(reg._component_means(t[:N]), 0, 1)  # (N, K, dim), eq. (8)
        return Attractors(
            Reading(reading), position, h, stiffness, damping, targets, np.zeros((N, dim)), None
        )
    kappa, k_max = float(settings.stiffness_scale), float(settings.k_max)
    # hat Sigma_XX,k of eq. (8): the spread across demonstrations given t, not along the path
    spread = (
        reg.cond_covariances
        if settings.stiffness == Stiffness.conditional
        else position.covariances[:, 1:, 1:]
    )
    stiffness = _psd_power(spread, -1.0, cap=k_max, scale=kappa)
    damping = _psd_power(stiffness, 0.5, scale=2.0)
    mu = position.means[:, 1:]
    targets = np.broadcast_to(mu, (N, K, dim)).copy()
    # the forcing term each demonstration needs under this field, regressed on t
    V, A = _differences(demos)
    Kt = np.einsum("tk,kij->tij", h, stiffness)
    Dt = np.einsum("tk,kij->tij", h, damping)
    pull = np.einsum("tk,kij,kj->ti", h, stiffness, mu)
    F = A - (pull - np.einsum("tij,ntj->nti", Kt, demos) - np.einsum("tij,ntj->nti", Dt, V))
    forcing_fit = fit_gmm(np.hstack([t, F.reshape(-1, dim)]), gmm.n_components, seed=seed, **em)
    forcing = forcing_fit.gmr([0]).predict(t[:N], covariance="paper")[0]
    return Attractors(
        Reading(reading), position, h, stiffness, damping, targets, forcing, forcing_fit
    )
