"""What every learner returns, and the one recorder that fills it.

A learner (:class:`~rcmskill.learning.base.Learner`) runs updates on a
:class:`~rcmskill.learning.problem.Problem`; before each update it reports the current noise-free
mean (its cost and path) and the batch of exploration rollouts it drew, to a :class:`Recorder`.
The learning curve is therefore the same quantity for every learner: the cost ``J`` of the mean
parameters against the exploration rollouts used before them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["LearningResult", "Recorder", "cost_at"]


@dataclass(frozen=True)
class LearningResult:
    """What a learning run returns.

    Attributes
    ----------
    cost : ndarray, shape (n_updates,)
        Cost ``J`` of the noise-free rollout of the current mean at each update, before it.
    rollouts : ndarray of int, shape (n_updates,)
        Exploration rollouts used before that mean (0 at the first update).
    spread : ndarray, shape (n_updates,)
        RMS distance (m) of the update's rollouts from the mean rollout, over the movement.
    noise : ndarray, shape (n_updates,)
        The exploration scale of each update (PI2's ``sigma``; each learner says what it
        reports).
    snapshot_updates : ndarray of int, shape (n_snapshots,)
    samples : ndarray, shape (n_snapshots, n_rollouts, n_steps, dim)
        The exploration rollouts' paths at ``snapshot_updates``.
    means : ndarray, shape (n_snapshots, n_steps, dim)
        The mean rollout's path at ``snapshot_updates``.
    theta : ndarray, shape (n_params,)
        The final mean parameters (after the last update).
    trajectory : ndarray, shape (n_steps, dim)
        Their path.
    final_cost : float
        Their cost ``J``.
    total_rollouts : int
        Exploration rollouts used in all.
    omega : ndarray, shape (dim, n_basis)
    goal : ndarray, shape (dim,)
    converged_at : int
        First update from which the mean cost stays within ``convergence_tol`` (relative) of
        ``final_cost``.
    extras : dict
        Learner-specific records.
    """

    cost: np.ndarray
    rollouts: np.ndarray
    spread: np.ndarray
    noise: np.ndarray
    snapshot_updates: np.ndarray
    samples: np.ndarray
    means: np.ndarray
    theta: np.ndarray
    trajectory: np.ndarray
    final_cost: float
    total_rollouts: int
    omega: np.ndarray
    goal: np.ndarray
    converged_at: int
    extras: dict = field(default_factory=dict)


class Recorder:
    """Collects a run's learning curve and snapshots, and makes the :class:`LearningResult`.

    Parameters
    ----------
    problem : Problem
    n_updates : int
        Updates the run will make (negative snapshots count from the end).
    snapshots : sequence of int
        Updates whose rollouts are kept (negative counts from the end; those beyond the run are
        dropped).
    convergence_tol : float
        Relative band around the final cost that defines ``converged_at``.
    """

    def __init__(self, problem, n_updates: int, snapshots=(), convergence_tol: float = 0.05):
        if n_updates < 1:
            raise ValueError(f"n_updates must be >= 1, got {n_updates}")
        self.problem, self.n_updates = problem, int(n_updates)
        self.convergence_tol = float(convergence_tol)
        # negative counts from the end; a snapshot beyond a short run is dropped
        n = self.n_updates
        self._snap = {int(u) % n for u in snapshots if -n <= int(u) < n}
        self.cost: list[float] = []
        self.rollouts: list[int] = []
        self.spread: list[float] = []
        self.noise: list[float] = []
        self._kept: list[tuple[int, np.ndarray, np.ndarray]] = []
        self._used = 0

    @property
    def used(self) -> int:
        """Exploration rollouts recorded so far."""
        return self._used

    def update(self, mean_cost: float, mean_path: np.ndarray, paths: np.ndarray, noise: float):
        """Record one update.

        Parameters
        ----------
        mean_cost : float
            ``J`` of the current mean, before the update.
        mean_path : ndarray, shape (n_steps, dim)
        paths : ndarray, shape (n_rollouts, n_steps, dim)
            The exploration rollouts of this update (their number is added to the budget used).
        noise : float
        """
        u = len(self.cost)
        self.cost.append(float(mean_cost))
        self.rollouts.append(self._used)
        self.noise.append(float(noise))
        # (rollout, axis, time) in C order, so that the sum adds up in one fixed order
        dev = np.subtract(paths.transpose(0, 2, 1), mean_path.T, order="C")
        self.spread.append(
            float(np.sqrt(np.einsum("kdt,kdt->", dev, dev) / (dev.size / dev.shape[1])))
        )
        if u in self._snap:
            self._kept.append((u, np.array(paths), np.array(mean_path)))
        self._used += len(paths)

    def result(self, theta: np.ndarray, extras: dict | None = None) -> LearningResult:
        """The run's result, with the final mean ``theta`` (n_params,) evaluated once more."""
        theta = np.asarray(theta, dtype=float)
        final = self.problem.rollout(theta[None])
        final_cost = float(self.problem.costs(theta[None], final)[0])
        cost = np.asarray(self.cost)
        band = self.convergence_tol * abs(final_cost)
        outside = np.flatnonzero(np.abs(cost - final_cost) > band)
        converged_at = int(outside[-1] + 1) if len(outside) else 0
        omega, goal = self.problem.split(theta)
        if self._kept:
            updates = np.array([k[0] for k in self._kept], dtype=int)
            samples = np.stack([k[1] for k in self._kept])
            means = np.stack([k[2] for k in self._kept])
        else:
            n, dim = self.problem.dmp.n_steps, self.problem.dim
            updates, samples, means = (
                np.zeros(0, int),
                np.zeros((0, 0, n, dim)),
                np.zeros((0, n, dim)),
            )
        return LearningResult(
            cost=cost,
            rollouts=np.asarray(self.rollouts, dtype=int),
            spread=np.asarray(self.spread),
            noise=np.asarray(self.noise),
            snapshot_updates=updates,
            samples=samples,
            means=means,
            theta=theta,
            trajectory=np.array(final.X[0]),
            final_cost=final_cost,
            total_rollouts=self._used,
            omega=np.array(omega),
            goal=np.array(goal),
            converged_at=converged_at,
            extras=dict(extras or {}),
        )


def cost_at(result, checkpoints) -> np.ndarray:
    """The mean's cost after at most ``c`` rollouts, for each checkpoint ``c``.

    Parameters
    ----------
    result : LearningResult
    checkpoints : array_like of int, shape (n,)
        Rollout counts.

    Returns
    -------
    ndarray, shape (n,)
        ``J`` of the last mean whose rollouts used are at most ``c``: the mean before update
        ``u`` has used ``result.rollouts[u]``, the final mean ``result.total_rollouts``
        (``result.final_cost``). NaN for a checkpoint before the first mean (``c < 0``).
    """
    used = np.r_[np.asarray(result.rollouts), result.total_rollouts]
    cost = np.r_[np.asarray(result.cost, dtype=float), result.final_cost]
    c = np.asarray(checkpoints)
    idx = np.searchsorted(used, c, side="right") - 1  # used is non-decreasing
    out = np.where(idx >= 0, cost[np.maximum(idx, 0)], np.nan)
    return out.astype(float)
