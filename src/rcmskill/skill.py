"""From demonstrations to a skill: GMM/GMR of the forcing term and of the position, and DMP weights.

The chain of sec. III.A-C: forcing targets ``F_t`` read off each demonstration
(:meth:`rcmskill.dmp.DMP.forcing_targets`); a K-component GMM on the pooled
``(t, F_t)`` (eqs. 3-6, Fig. 4); its GMR mean and covariance of ``F`` along the
movement (eqs. 7-10, Fig. 5); the DMP weights ``omega`` fitted by least squares to
that mean, which PI2 then adapts. A second GMM on ``(t, X_t)`` gives the
attractor path of the mixture-of-attractors reproduction of eq. (2) (Fig. 3).

The GMMs take the time step ``t`` (in samples) as their input: it is a
one-to-one function of the phase, ``t = -ln(s) / alpha_s``, but it does not
crowd the last half of the movement into ``s < 0.007`` (README, "Reading of
the paper").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dmp import DMP, Rollout, reproduce_attractors
from .gmr import GMR, MixtureFit, fit_gmm

__all__ = ["Skill", "learn_skill"]


@dataclass(frozen=True)
class Skill:
    """A skill learned from demonstrations.

    Attributes
    ----------
    dmp : DMP
    goal : ndarray, shape (dim,)
        The goal ``g`` the forcing targets were read against.
    forcing : MixtureFit
        GMM on ``(t, F)``, features ``1 + dim``.
    position : MixtureFit or None
        GMM on ``(t, X)``.
    forcing_mean : ndarray, shape (n_steps, dim)
        GMR mean of ``F / a`` at every step (eq. 10); ``a = 1`` with the default
        ``scaling="none"``, so this is the forcing term in metres.
    forcing_cov : ndarray, shape (n_steps, dim, dim)
        GMR covariance of ``F`` at every step (eq. 10 or the exact one).
    position_mean : ndarray, shape (n_steps, dim), or None
        GMR mean of ``X``: the attractor path of eq. (2).
    omega : ndarray, shape (dim, n_basis)
        DMP weights fitted to ``forcing_mean``.
    start : ndarray, shape (dim,)
        Where the skill starts at rest: the demonstrations' mean start. ``omega``
        is fitted so that eq. (1) rests there at ``t = 0`` (``F_0 = K_p (X_0 - g)``)
        and joins the GMR's forcing term within ``start_blend`` samples; a rollout
        from elsewhere first jumps (in about ten samples) onto the learned path.
    """

    dmp: DMP
    goal: np.ndarray
    forcing: MixtureFit
    position: MixtureFit | None
    forcing_mean: np.ndarray
    forcing_cov: np.ndarray
    position_mean: np.ndarray | None
    omega: np.ndarray

    start: np.ndarray

    @property
    def time(self) -> np.ndarray:
        """GMM input: the time step of every sample, shape (n_steps,)."""
        return self.dmp.dt * np.arange(self.dmp.n_steps)

    def forcing_gmr(self) -> GMR:
        """The regression of ``F`` on ``t``."""
        return self.forcing.gmr([0])

    def reproduce(self, x0: np.ndarray, k_p: float | None = None) -> Rollout:
        """Eq. (2) reproductions from starts ``x0`` of shape (n, dim): arrays (n, n_steps, dim).

        ``k_p`` is the attractors' stiffness ``K_k^p`` (default the DMP's).
        """
        if self.position_mean is None:
            raise ValueError("this skill was learned with position=False: no attractor path")
        return reproduce_attractors(self.dmp, self.position_mean, x0, k_p)

    def rollout(self, x0: np.ndarray, goal: np.ndarray | None = None) -> Rollout:
        """The DMP of eq. (1) with the learned ``omega`` from ``x0`` (dim,) to ``goal``."""
        return self.dmp.rollout(self.omega, self.goal if goal is None else goal, x0)


def learn_skill(
    demos: np.ndarray,
    dmp: DMP,
    *,
    goal: np.ndarray | None = None,
    n_components: int = 10,
    tol: float = 1e-4,
    max_iter: int = 500,
    reg_covar: float = 1e-6,
    covariance: str = "paper",
    init: str = "time",
    position: bool = True,
    start_blend: int = 100,
    seed: int | np.random.Generator = 0,
) -> Skill:
    """Learn the skill from demonstrations.

    Parameters
    ----------
    demos : ndarray, shape (n_demos, n_steps, dim)
        Demonstrations normalised to the DMP's number of steps.
    dmp : DMP
    goal : ndarray, shape (dim,), optional
        Default: the mean of the demonstrations' last samples.
    n_components : int
        ``K`` of both GMMs (10 in the paper).
    tol, max_iter, reg_covar
        EM settings (see :func:`rcmskill.gmr.fit_gmm`).
    covariance : {"paper", "exact"}
        GMR covariance of eq. (10) or the law of total variance.
    init : {"time", "kmeans"}
        EM initialisation (:func:`rcmskill.gmr.fit_gmm`).
    position : bool
        Also fit the position GMM of eq. (2) (``position`` and ``position_mean``
        are None without it).
    start_blend : int
        Samples over which the fitted forcing term passes from the start's rest
        value to the GMR mean (a raised-cosine blend). The GMR mean at ``t = 0``
        is that of the components there, a few mm from the demonstrations' mean
        start; without the blend the DMP would jump that far in ten samples.
    seed : int or numpy.random.Generator
        Seeds both EM initialisations (one generator, drawn in turn).

    Returns
    -------
    Skill
    """
    demos = np.asarray(demos, dtype=float)
    if demos.ndim != 3 or demos.shape[1] != dmp.n_steps:
        raise ValueError(f"demos must have shape (n_demos, {dmp.n_steps}, dim), got {demos.shape}")
    n, n_steps, dim = demos.shape
    goal = demos[:, -1].mean(axis=0) if goal is None else np.asarray(goal, dtype=float)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    t = np.broadcast_to(dmp.dt * np.arange(n_steps), (n, n_steps)).reshape(-1, 1)
    # the shape each demonstration needs, per unit of its own factor a (eq. 1)
    F = dmp.forcing_targets(demos, np.broadcast_to(goal, (n, dim)))
    F = F / dmp.scale(demos[:, 0], goal)[:, None, :]
    em = {"tol": tol, "max_iter": max_iter, "reg_covar": reg_covar, "init": init}
    forcing = fit_gmm(np.hstack([t, F.reshape(-1, dim)]), n_components, seed=rng, **em)
    query = t[:n_steps]
    f_mean, f_cov = forcing.gmr([0]).predict(query, covariance=covariance)
    fit_x, x_mean = None, None
    if position:
        fit_x = fit_gmm(np.hstack([t, demos.reshape(-1, dim)]), n_components, seed=rng, **em)
        x_mean = fit_x.gmr([0]).predict(query)[0]
    start = demos[:, 0].mean(axis=0)
    target = f_mean.copy()
    if start_blend > 0:
        rest = dmp.k_p * (start - goal) / dmp.scale(start, goal)  # F_0 at rest, per unit a
        w = 0.5 + 0.5 * np.cos(np.pi * np.clip(np.arange(n_steps) / start_blend, 0.0, 1.0))
        target += w[:, None] * (rest - f_mean[0])
    omega = dmp.fit_forcing(target, np.ones(dim))
    return Skill(dmp, goal, forcing, fit_x, f_mean, f_cov, x_mean, omega, start)
