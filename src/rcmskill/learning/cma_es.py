"""CMA-ES (Hansen and Ostermeier 2001) from the ``cma`` package, in the held start's null space.

CMA-ES searches the whitened coordinates ``z`` of :mod:`._subspace`, ``theta = theta0 + B z`` with
``B = diag(s) Q``: every candidate keeps ``A theta = b``, and the change of variables scales each
parameter by its initial exploration ``s`` (:meth:`~rcmskill.learning.problem.Problem.exploration`,
``sigma / (|a_d| c_j)``), so that a unit step of any coordinate moves the forcing term by about
``sigma`` metres. Unscaled, the parameters differ in sensitivity by orders of magnitude (the late
basis functions, of small ``c_j``, barely move the path) and CMA-ES spends its budget learning that.
The initial step size ``sigma0`` is in units of that exploration (1: the same first exploration as
PI2's), and CMA-ES's mean ``es.mean`` is the learner's mean.

Random numbers come from the run's generator through the ``randn`` option; with it the ``seed``
option would be ignored, and it is set to NaN so that ``cma`` leaves the global
``numpy.random`` state alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._settings import between, integer, positive, setting
from ._subspace import Subspace
from .base import Learner

__all__ = ["CMAES", "CMAESSettings"]


@dataclass
class CMAESSettings:
    """Settings of :class:`CMAES`.

    The defaults were tuned on the new-RCM task (learner seeds 1000-1003, 5,000 rollouts): the
    package's covariance learning rates are raised to ``c_1 + c_mu = 0.025``, some 18 times its
    defaults for these 87 free parameters (0.04 did as well at 5,000 rollouts and diverged
    after 10,000 on both tasks; 0.07 within 5,000); the initial step is 0.3 of the common
    initial exploration.

    Attributes
    ----------
    popsize : int
        ``lambda``, candidates per generation (>= 2).
    sigma0 : float
        Initial step size in units of the initial exploration (> 0).
    diagonal : int
        Generations with a diagonal covariance before the full one (``CMA_diagonal``; 0: full
        from the start; < 0: diagonal throughout, sep-CMA-ES).
    active : bool
        Active covariance update (``CMA_active``): the worst candidates shrink the covariance.
    covariance_rate : float
        At least this ``c_1 + c_mu``, in [0, 1): where the package's defaults (about
        ``2 / n^2`` and ``2 mu_eff / n^2``, which for some 90 parameters need thousands of
        generations to learn a covariance) are lower, both are scaled up to it (``CMA_on``);
        0 keeps them. From about 0.04 the active update makes the covariance indefinite and the
        run diverges. A rate rather than a multiplier, because the defaults fall with the
        dimension: 30 times them is 0.04 for 87 parameters and 0.6 for 21. The rates are
        those of the full covariance: sep-CMA-ES (``diagonal < 0``) already learns its
        variances some ``n / 3`` times faster, and suits 0.
    """

    popsize: int = setting(20, rule=integer(2, 100_000))
    sigma0: float = setting(0.3, rule=positive)
    diagonal: int = setting(0, rule=integer())
    active: bool = True
    covariance_rate: float = setting(0.025, rule=between(0.0, 1.0, open_hi=True))


class CMAES(Learner):
    """CMA-ES in the whitened null space of the held start.

    ``noise`` in the result is ``noise`` times CMA-ES's step size times the RMS standard
    deviation of its covariance; ``extras["sigma"]`` the final step size, ``extras["CMA_on"]``
    the multiplier of the covariance learning rates.
    """

    name = "cma_es"
    Settings = CMAESSettings

    @property
    def batch(self) -> int:
        """CMA-ES's population, ``popsize``."""
        return int(self.settings.popsize)

    def _start(self, problem, noise: float, goal_noise: float, rng) -> dict:
        s = self.settings
        space = Subspace.of(problem, noise, goal_noise)
        if space.dim < 2:
            raise ValueError(
                f"CMA-ES needs at least 2 free parameters, the problem has {space.dim}"
            )
        state = {"problem": problem, "space": space, "rng": rng}
        diagonal = True if s.diagonal < 0 else int(s.diagonal)
        opts = {
            "popsize": int(s.popsize),
            "seed": np.nan,
            # every draw from the run's generator, which _ask sets
            "randn": lambda lam, n: state["rng"].standard_normal((lam, n)),
            "CMA_diagonal": diagonal,
            "CMA_active": bool(s.active),
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
            "maxfevals": np.inf,
            # the run has a fixed budget: no stopping rule may end it early
            "tolfun": 0,
            "tolx": 0,
            "tolfunhist": 0,
            "tolstagnation": np.inf,
            "tolflatfitness": np.inf,
        }
        import cma  # 0.8 s of imports (scipy.stats), paid by the runs that use it

        es = cma.CMAEvolutionStrategy(np.zeros(space.dim), float(s.sigma0), opts)
        default_rate = es.sp.c1 + es.sp.cmu  # the package's, for this dimension and popsize
        if s.covariance_rate > default_rate:
            opts["CMA_on"] = s.covariance_rate / default_rate
            es = cma.CMAEvolutionStrategy(np.zeros(space.dim), float(s.sigma0), opts)
        state.update(es=es, CMA_on=float(opts.get("CMA_on", 1.0)))
        return state

    def _scale(self, state, update: int) -> float:
        es = state["es"]
        return es.sigma * np.sqrt(np.mean(es.sm.variances))

    def _ask(self, state, update: int, rng) -> np.ndarray:
        state["rng"] = rng
        es = state["es"]
        z = np.asarray(es.ask())
        state["z"] = z
        return state["space"].theta(np.vstack([es.mean, z]))  # row 0: the mean

    def _tell(self, state, theta, rollout) -> float:
        J = state["problem"].costs(theta, rollout)
        state["es"].tell(list(state["z"]), J[1:].tolist())
        return float(J[0])

    def _mean(self, state) -> np.ndarray:
        return state["space"].theta(state["es"].mean)

    def _extras(self, state) -> dict:
        return {"sigma": float(state["es"].sigma), "CMA_on": state["CMA_on"]}
