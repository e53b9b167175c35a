"""What PI-BB and PI2-CMA share: a Gaussian over the whitened coordinates, sampled (in mirrored
pairs) around the mean, its covariance adapted or decaying within bounds.

Both learners keep their mean ``z`` in the whitened coordinates of the held start
(:mod:`._subspace`) and their exploration as an :class:`~._covariance.Exploration`; they differ
only in how an update weighs the batch (:meth:`GaussianLearner._tell`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ..core._settings import fraction, integer, setting
from ._covariance import AT_LEAST_ONE, Exploration, Structure
from ._subspace import Subspace
from .base import Learner

__all__ = ["CovarianceUpdate", "GaussianLearner", "GaussianSettings"]


class CovarianceUpdate(enum.StrEnum):
    """How the exploration covariance changes after an update."""

    #: Adapted from the weighted samples (low-pass filtered, bounded).
    adapt = "adapt"
    #: Shrunk geometrically, ``decay`` on the standard deviations.
    decay = "decay"


@dataclass
class GaussianSettings:
    """The exploration of PI-BB and PI2-CMA.

    Attributes
    ----------
    covariance : CovarianceUpdate
        Adapt ``Sigma`` from the weighted samples, or shrink it by ``decay`` every update.
    decay : float
        Factor on the standard deviations per update for ``covariance="decay"``, in (0, 1].
    structure : Structure
        A variance per whitened coordinate (close to one per basis function,
        :mod:`rcmskill.learning._subspace`), one covariance per DMP dimension (its weights and
        its goal), or one over all parameters.
    n_rollouts : int
        ``K``, exploration rollouts per update (>= 2).
    learning_rate : float
        ``eta`` of the low-pass filter ``(1 - eta) Sigma + eta Sigma_hat``, in (0, 1].
    min_std, max_std : float
        Bounds on the exploration in every direction, as a fraction of the initial one
        (``0 < min_std <= 1 <= max_std``): against premature collapse and blow-up.
    mirrored : bool
        Draw the rollouts in mirrored pairs ``+eps, -eps`` (antithetic sampling; ``n_rollouts``
        even).
    """

    n_rollouts: int = setting(10, rule=integer(2, 100_000))
    covariance: CovarianceUpdate = CovarianceUpdate.adapt
    decay: float = setting(0.99, rule=fraction)
    structure: Structure = Structure.diagonal
    learning_rate: float = setting(0.5, rule=fraction)
    min_std: float = setting(0.01, rule=fraction)
    max_std: float = setting(3.0, rule=AT_LEAST_ONE)
    mirrored: bool = True


class GaussianLearner(Learner):
    """A learner whose exploration is a Gaussian over the whitened coordinates (PI-BB, PI2-CMA).

    ``noise`` in the result is ``noise`` times the RMS standard
    deviation of the covariance relative to the initial one; ``extras["covariance"]`` the final
    covariance of the whitened coordinates, shape (n_free, n_free), and ``extras["basis"]``
    their ``B`` (n_params, n_free): the covariance of ``theta`` is ``B C B^T``.
    """

    def _validate(self) -> None:
        s = self.settings
        if s.mirrored and s.n_rollouts % 2:
            raise ValueError(
                f"{type(s).__name__}.n_rollouts={s.n_rollouts!r} is invalid: mirrored "
                "sampling needs an even number"
            )

    def _start(self, problem, noise: float, goal_noise: float, rng) -> dict:
        s = self.settings
        space = Subspace.of(problem, noise, goal_noise)
        explore = Exploration(
            space.dim, space.blocks, structure=s.structure, min_std=s.min_std, max_std=s.max_std
        )
        return {"problem": problem, "space": space, "explore": explore, "mean": np.zeros(space.dim)}

    def _scale(self, state, update: int) -> float:
        return state["explore"].rms

    def _draw(self, state, rng) -> np.ndarray:
        """One update's samples of the whitened coordinates, shape (K, n_free)."""
        K = int(self.settings.n_rollouts)
        dz = state["explore"].sample(rng, K // 2 if self.settings.mirrored else K)
        if self.settings.mirrored:
            dz = np.concatenate([dz, -dz])
        return dz

    def _explore(self, state, estimate, variances) -> None:
        """Adapt the covariance to ``estimate()`` (of the whitened coordinates; with a diagonal
        structure to ``variances()``, its diagonal alone) or decay it."""
        s, explore = self.settings, state["explore"]
        if s.covariance == "adapt":
            explore.adapt(variances() if explore.diagonal else estimate(), s.learning_rate)
        else:
            explore.decay(s.decay)

    def _mean(self, state) -> np.ndarray:
        return state["space"].theta(state["mean"])

    def _snapshot(self, state) -> tuple:
        return state["mean"].copy(), state["explore"].snapshot()

    def _restore(self, state, snapshot) -> None:
        mean, explore = snapshot
        state["mean"] = mean.copy()
        state["explore"].restore(explore)

    def _extras(self, state) -> dict:
        return {"covariance": state["explore"].cov, "basis": state["space"].basis}
