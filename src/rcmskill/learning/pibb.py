"""PI-BB: episodic, black-box PI2 (Stulp and Sigaud 2012, 2013).

One update draws ``K`` parameter vectors ``theta_k ~ N(theta, Sigma)``, rolls them out in one
batch, and charges each its whole cost ``J_k`` (:meth:`rcmskill.learning.problem.Problem.costs`, the
control cost included). The weights are PI2's, over whole rollouts instead of per step,

``P_k = exp(-h (J_k - min J) / (max J - min J)) / sum_l exp(...)``  (uniform if all ``J`` equal),

the new mean is ``sum_k P_k theta_k``, and ``Sigma`` either decays geometrically or is adapted:
``Sigma_hat = sum_k P_k (theta_k - theta)(theta_k - theta)^T`` around the *old* mean, low-pass
filtered with the old ``Sigma`` and bounded (:mod:`._covariance`). Everything happens in the
whitened coordinates of the held start (:mod:`._subspace`): every sample and every mean keeps
``A theta = b``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._settings import fraction, integer, positive, setting
from ._gaussian import CovarianceUpdate, GaussianLearner, GaussianSettings

__all__ = ["PIBB", "CovarianceUpdate", "PIBBSettings", "pibb_weights"]


@dataclass
class PIBBSettings(GaussianSettings):
    """Settings of :class:`PIBB` (and its exploration's, :class:`~._gaussian.GaussianSettings`).

    The defaults were tuned on the new-RCM task (learner seeds 1000-1003, 5,000 rollouts): a
    diagonal covariance adapted at rate 0.3 from 20 rollouts in mirrored pairs, with a mild
    eliteness, bounded below at 0.03 of the initial exploration; a full or per-axis covariance
    estimated from 20 weighted rollouts is too noisy for some 90 parameters and collapses.

    Attributes
    ----------
    h : float
        Eliteness of the weights (> 0); PI2's ``lambda``.
    """

    n_rollouts: int = setting(20, rule=integer(2, 100_000))
    h: float = setting(3.0, rule=positive)
    learning_rate: float = setting(0.3, rule=fraction)
    min_std: float = setting(0.03, rule=fraction)


def pibb_weights(costs: np.ndarray, h: float) -> np.ndarray:
    """PI-BB's weights of whole rollouts.

    Parameters
    ----------
    costs : ndarray, shape (n_rollouts,)
    h : float
        Eliteness.

    Returns
    -------
    P : ndarray, shape (n_rollouts,)
        ``exp(-h (J_k - min J) / (max J - min J))`` normalised; uniform where all costs are
        equal.
    """
    costs = np.asarray(costs, dtype=float)
    span = costs.max() - costs.min()
    if not span > 0:
        return np.full(len(costs), 1.0 / len(costs))
    w = np.exp(-h * (costs - costs.min()) / span)
    return w / w.sum()


class PIBB(GaussianLearner):
    """PI-BB with a decaying or adapted exploration covariance (see :class:`GaussianLearner`)."""

    name = "pibb"
    Settings = PIBBSettings

    def _ask(self, state, update: int, rng) -> np.ndarray:
        dz, mean = self._draw(state, rng), state["mean"]
        state["dz"] = dz
        return state["space"].theta(np.vstack([mean, mean + dz]))  # row 0: the mean

    def _tell(self, state, theta, rollout) -> tuple[float, np.ndarray]:
        dz = state["dz"]
        J = state["problem"].costs(theta, rollout)
        P = pibb_weights(J[1:], self.settings.h)
        state["mean"] = state["mean"] + P @ dz
        self._explore(state, lambda: (dz * P[:, None]).T @ dz, lambda: P @ (dz * dz))
        return float(J[0]), J[1:]
