"""From demonstrations to a skill: GMM/GMR of the forcing term, and DMP weights.

The chain of sec. III.A-C: forcing targets ``F_t`` read off each demonstration
(:meth:`rcmskill.core.dmp.DMP.forcing_targets`); a K-component GMM on the pooled
``(t, F_t)`` (eqs. 3-6, Fig. 4); its GMR mean and covariance of ``F`` along the
movement (eqs. 7-10, Fig. 5); the DMP weights ``omega`` fitted by least squares to
that mean, which PI2 then adapts. (The mixture of attractors of eq. (2), Fig. 3, is
:mod:`rcmskill.core.attractors`.)

The GMMs take the time step ``t`` (in samples) as their input: it is a
one-to-one function of the phase, ``t = -ln(s) / alpha_s``, but it does not
crowd the last half of the movement into ``s < 0.007`` (docs/method.md, "GMM input and
EM").

A skill is saved and loaded losslessly as plain numbers (:meth:`Skill.to_dict`,
:meth:`Skill.from_dict`): JSON keeps every float64 exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._settings import integer, setting
from .dmp import DMP, Rollout
from .gmr import GMR, GMMSettings, MixtureFit, fit_gmm

__all__ = ["Skill", "SkillSettings", "learn_skill"]


@dataclass
class SkillSettings(GMMSettings):
    """The forcing term's GMM/GMR (:class:`~rcmskill.core.gmr.GMMSettings`) and the start.

    Attributes
    ----------
    start_blend : int
        Samples over which the fitted forcing term passes from the start's rest value to the
        GMR mean (a raised-cosine blend; 0: none). The GMR mean at ``t = 0`` is that of the
        components there, a few mm from the demonstrations' mean start; without the blend the
        DMP would jump that far in ten samples.
    """

    start_blend: int = setting(100, rule=integer(0))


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
    forcing_mean : ndarray, shape (n_steps, dim)
        GMR mean of ``F / a`` at every step (eq. 10); ``a = 1`` with the default
        ``scaling="none"``, so this is the forcing term in metres.
    forcing_cov : ndarray, shape (n_steps, dim, dim)
        GMR covariance of ``F`` at every step (eq. 10 or the exact one).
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
    forcing_mean: np.ndarray
    forcing_cov: np.ndarray
    omega: np.ndarray
    start: np.ndarray

    @property
    def time(self) -> np.ndarray:
        """GMM input: the time step of every sample, shape (n_steps,)."""
        return self.dmp.dt * np.arange(self.dmp.n_steps)

    def forcing_gmr(self) -> GMR:
        """The regression of ``F`` on ``t``."""
        return self.forcing.gmr([0])

    def rollout(self, x0: np.ndarray, goal: np.ndarray | None = None) -> Rollout:
        """The DMP of eq. (1) with the learned ``omega`` from ``x0`` (dim,) to ``goal``."""
        return self.dmp.rollout(self.omega, self.goal if goal is None else goal, x0)

    def to_dict(self) -> dict:
        """The skill as plain numbers and lists (lossless through JSON)."""
        f = self.forcing
        return {
            "dmp": self.dmp.settings(),
            "goal": self.goal.tolist(),
            "start": self.start.tolist(),
            "omega": self.omega.tolist(),
            "forcing_gmm": {
                "priors": f.priors.tolist(),
                "means": f.means.tolist(),
                "covariances": f.covariances.tolist(),
                "n_iter": f.n_iter,
                "converged": f.converged,
                "log_likelihood": f.log_likelihood,
            },
            "forcing_mean": self.forcing_mean.tolist(),
            "forcing_cov": self.forcing_cov.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> Skill:
        """The skill :meth:`to_dict` wrote, exactly."""
        g = d["forcing_gmm"]
        forcing = MixtureFit(
            priors=np.asarray(g["priors"], dtype=float),
            means=np.asarray(g["means"], dtype=float),
            covariances=np.asarray(g["covariances"], dtype=float),
            n_iter=int(g["n_iter"]),
            converged=bool(g["converged"]),
            log_likelihood=float(g["log_likelihood"]),
        )
        return cls(
            dmp=DMP(**d["dmp"]),
            goal=np.asarray(d["goal"], dtype=float),
            forcing=forcing,
            forcing_mean=np.asarray(d["forcing_mean"], dtype=float),
            forcing_cov=np.asarray(d["forcing_cov"], dtype=float),
            omega=np.asarray(d["omega"], dtype=float),
            start=np.asarray(d["start"], dtype=float),
        )


def learn_skill(
    demos: np.ndarray,
    *,
    dmp: DMP | None = None,
    settings: SkillSettings | None = None,
    goal: np.ndarray | None = None,
    seed: int | np.random.Generator = 0,
) -> Skill:
    """Learn the skill from demonstrations (sec. III.A-C, eqs. 1-10).

    Parameters
    ----------
    demos : ndarray, shape (n_demos, n_steps, dim)
        Demonstrations normalised to a common number of steps.
    dmp : DMP, optional
        Default: the paper's, ``DMP(n_steps=n_steps)``.
    settings : SkillSettings, optional
        EM, GMR and the start's blend; default the paper's (K = 10, eq. (10)).
    goal : ndarray, shape (dim,), optional
        Default: the mean of the demonstrations' last samples.
    seed : int or numpy.random.Generator
        Seeds the EM initialisation.

    Returns
    -------
    Skill

    Examples
    --------
    >>> skill = learn_skill(demos)                # demos (7, 1000, 3)
    >>> X = skill.rollout(skill.start).X[0]       # the demonstrated skill, (1000, 3)
    """
    demos = np.asarray(demos, dtype=float)
    if demos.ndim == 3 and dmp is None:
        dmp = DMP(n_steps=demos.shape[1])
    gmm = SkillSettings() if settings is None else settings
    if demos.ndim != 3 or demos.shape[1] != dmp.n_steps:
        raise ValueError(f"demos must have shape (n_demos, {dmp.n_steps}, dim), got {demos.shape}")
    n, n_steps, dim = demos.shape
    goal = demos[:, -1].mean(axis=0) if goal is None else np.asarray(goal, dtype=float)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    t = np.broadcast_to(dmp.dt * np.arange(n_steps), (n, n_steps)).reshape(-1, 1)
    # the shape each demonstration needs, per unit of its own factor a (eq. 1)
    F = dmp.forcing_targets(demos, np.broadcast_to(goal, (n, dim)))
    F = F / dmp.scale(demos[:, 0], goal)[:, None, :]
    em = {"tol": gmm.tol, "max_iter": gmm.max_iter, "reg_covar": gmm.reg_covar, "init": gmm.init}
    forcing = fit_gmm(np.hstack([t, F.reshape(-1, dim)]), gmm.n_components, seed=rng, **em)
    query = t[:n_steps]
    f_mean, f_cov = forcing.gmr([0]).predict(query, covariance=gmm.covariance)
    start = demos[:, 0].mean(axis=0)
    target = f_mean.copy()
    if gmm.start_blend > 0:
        rest = dmp.k_p * (start - goal) / dmp.scale(start, goal)  # F_0 at rest, per unit a
        blend = np.clip(np.arange(n_steps) / gmm.start_blend, 0.0, 1.0)
        w = 0.5 + 0.5 * np.cos(np.pi * blend)
        target += w[:, None] * (rest - f_mean[0])
    omega = dmp.fit_forcing(target, np.ones(dim))
    return Skill(dmp, goal, forcing, f_mean, f_cov, omega, start)
