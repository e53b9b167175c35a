"""CMA-ES (Hansen and Ostermeier 2001) from the ``cma`` package, in the held start's null space.

CMA-ES searches the whitened coordinates ``z`` of :mod:`._subspace`, ``theta = theta0 + B z`` with
``B = diag(s) Q``: every candidate keeps ``A theta = b``, and the change of variables scales each
parameter by its initial exploration ``s`` (:meth:`~rcmskill.learning.problem.Problem.exploration`,
``sigma / (|a_d| c_j)``), so that a unit step of any coordinate moves the forcing term by about
``sigma`` metres. Unscaled, the parameters differ in sensitivity by orders of magnitude (the late
basis functions, of small ``c_j``, barely move the path) and CMA-ES spends its budget learning that.
The initial step size ``sigma0`` is in units of that exploration (1: the same first exploration as
PI2's). The learner's mean is the distribution's mean, ``es.gp.pheno(es.mean)``: ``es.mean`` is
pycma's genotype, which its ``alleviate_conditioning`` (at a condition number of 1e12, some
40,000 rollouts into a run here) maps linearly; read as the mean, it made long runs look as if
they diverged.

Restarts. The guard of :class:`~rcmskill.learning.base.Learner` restarts CMA-ES in place when
pycma's own numerical criteria fire (:data:`NUMERICAL`: ``tolconditioncov`` and the like), and
rolls it back to its best mean. Either starts a new ``cma`` instance whose coordinates ``y`` are
whitened by the distribution restarted from, ``z = c + L y`` (``c`` its mean, ``L`` the square
root of its covariance), at ``y = 0`` with step 1 and ``C = I``: its first distribution is the
one restarted from, and its covariance is as well conditioned as at a start. Until the first
restart ``c = 0`` and ``L = I``, and the run is pycma's own.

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

__all__ = ["CMAES", "CMAESSettings", "NUMERICAL"]

#: pycma's termination criteria that signal a numerical breakdown (a restart), not convergence.
NUMERICAL = ("tolconditioncov", "noeffectaxis", "noeffectcoord", "tolupsigma")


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
        state = {"problem": problem, "space": space, "rng": rng, "c": None, "L": None}
        state["es"], state["CMA_on"] = self._new_es(state, float(s.sigma0))
        state["restarts"] = 0
        return state

    def _new_es(self, state, sigma0: float):
        """A ``cma`` instance at ``y = 0`` with step ``sigma0`` and the learning rates raised
        to ``covariance_rate``; and the multiplier ``CMA_on``."""
        import cma  # 0.8 s of imports (scipy.stats), paid by the runs that use it

        s, dim = self.settings, state["space"].dim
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
        es = cma.CMAEvolutionStrategy(np.zeros(dim), sigma0, opts)
        default_rate = es.sp.c1 + es.sp.cmu  # the package's, for this dimension and popsize
        if s.covariance_rate > default_rate:
            opts["CMA_on"] = s.covariance_rate / default_rate
            es = cma.CMAEvolutionStrategy(np.zeros(dim), sigma0, opts)
        return es, float(opts.get("CMA_on", 1.0))

    @staticmethod
    def _z(state, y: np.ndarray) -> np.ndarray:
        """``z = c + L y`` (rows of ``y``), or ``y`` itself before the first restart."""
        if state["L"] is None:
            return y
        return state["c"] + y @ state["L"].T

    @staticmethod
    def _factor(state) -> np.ndarray:
        """The square root ``A`` of the search distribution's covariance in ``z`` (dim, dim):
        ``L T sigma diag(sigma_vec) B diag(D)`` (``T`` the genotype-phenotype map)."""
        es = state["es"]
        n = es.N
        sv = np.asarray(es.sigma_vec.scaling, dtype=float) * np.ones(n)
        B = np.asarray(es.sm.B) if np.ndim(es.sm.B) == 2 else np.eye(n)
        A = (sv[:, None] * B) * np.asarray(es.sm.D, dtype=float) * es.sigma
        if not es.gp.isidentity:
            A = es.gp._tf_matrix @ A
        return A if state["L"] is None else state["L"] @ A

    @staticmethod
    def _plain(state) -> bool:
        """No restart and no change of pycma's coordinates yet: its own numbers hold."""
        es = state["es"]
        return state["L"] is None and es.gp.isidentity and np.all(es.sigma_vec.scaling == 1)

    def _scale(self, state, update: int) -> float:
        es = state["es"]
        if self._plain(state):
            return es.sigma * np.sqrt(np.mean(es.sm.variances))
        A = self._factor(state)  # RMS standard deviation of the distribution in z
        return float(np.sqrt(np.sum(A * A) / len(A)))

    def _ask(self, state, update: int, rng) -> np.ndarray:
        state["rng"] = rng
        es = state["es"]
        y = np.asarray(es.ask())
        state["y"] = y
        mean = self._z(state, es.gp.pheno(es.mean)[None])[0]
        return state["space"].theta(np.vstack([mean, self._z(state, y)]))  # row 0: the mean

    def _tell(self, state, theta, rollout) -> tuple[float, np.ndarray]:
        J = state["problem"].costs(theta, rollout)
        state["es"].tell(list(state["y"]), J[1:].tolist())
        return float(J[0]), J[1:]

    def _mean(self, state) -> np.ndarray:
        es = state["es"]
        return state["space"].theta(self._z(state, es.gp.pheno(es.mean)[None])[0])

    def _extras(self, state) -> dict:
        return {
            "sigma": float(state["es"].sigma),
            "CMA_on": state["CMA_on"],
            "restarts": state["restarts"],
        }

    # -- the guard ------------------------------------------------------------------------
    def _snapshot(self, state) -> tuple:
        """The distribution's mean and what its square root is made of (copies: pycma
        updates them in place)."""
        es = state["es"]
        mean = self._z(state, es.gp.pheno(es.mean)[None])[0].copy()
        parts = (
            float(es.sigma),
            np.array(es.sigma_vec.scaling, dtype=float) * np.ones(es.N),
            np.array(es.sm.B) if np.ndim(es.sm.B) == 2 else np.eye(es.N),
            np.array(es.sm.D, dtype=float),
            None if es.gp.isidentity else np.array(es.gp._tf_matrix),
            state["L"],
        )
        return mean, parts

    def _restore(self, state, snapshot) -> None:
        mean, (sigma, sv, B, D, T, L) = snapshot
        A = (sv[:, None] * B) * D * sigma
        if T is not None:
            A = T @ A
        self._whitened(state, mean, A if L is None else L @ A)

    def _breakdown(self, state) -> list[str]:
        return [k for k in state["es"].stop() if k in NUMERICAL]

    def _restart(self, state, signals: list[str]) -> None:
        es = state["es"]
        es.sm.update_now(-1)  # B and D of the current C
        self._whitened(state, self._z(state, es.gp.pheno(es.mean)[None])[0], self._factor(state))

    def _whitened(self, state, mean: np.ndarray, factor: np.ndarray) -> None:
        """A new instance in ``z = mean + factor y``: the same distribution, ``C = I``."""
        state["c"], state["L"] = np.array(mean), np.array(factor)
        state["es"], _ = self._new_es(state, 1.0)
        state["restarts"] += 1
