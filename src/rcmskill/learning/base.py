"""The learner contract, and the one loop every learner runs.

A learner changes the parameters ``theta`` of a :class:`~rcmskill.learning.problem.Problem` (the
DMP's weights ``omega`` flattened row-major, then the goal ``g`` where the task learns it) and
sees the task only through it: batches of rollouts, their costs, and the linear equalities
``A theta = b`` of the held start. Every learner is a :class:`Learner`: its :meth:`Learner.run`
is written once here, and a learner supplies three steps,

- ``_start``: the state of a run (its mean and exploration) from the problem and the initial
  exploration;
- ``_ask``: the parameters of one update's batch, row 0 the current mean, then ``K`` exploration
  samples;
- ``_tell``: the update from the batch's rollouts; returns the mean's cost ``J``.

The learning curve is therefore the same quantity for every learner: the cost of the noise-free
mean before each update against the exploration rollouts used before it (the mean's own rollout
is a measurement and is not counted).
"""

from __future__ import annotations

import abc
import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from ..core._settings import check, integer, nonnegative
from .result import LearningResult, Recorder

__all__ = ["Learner", "check_run", "generator"]


def check_run(problem, budget: int, per_update: int, noise: float, goal_noise: float, rng) -> int:
    """Check the arguments of :meth:`Learner.run`; return the number of updates.

    Raises
    ------
    ValueError
        If ``budget`` does not pay for one update of ``per_update`` rollouts, if ``noise`` is
        not finite and >= 0, if ``goal_noise`` is not finite and >= 0 (> 0 where the goal is
        learned), if neither explores, or if ``rng`` is not a :class:`numpy.random.Generator`.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if not (integer().holds(budget) and budget >= per_update):
        raise ValueError(
            f"budget={budget!r} must be an integer >= {per_update} (the rollouts of one update)"
        )
    if not nonnegative.holds(noise):
        raise ValueError(f"noise={noise!r} must be finite and >= 0 (m of forcing term)")
    if not nonnegative.holds(goal_noise):
        raise ValueError(f"goal_noise={goal_noise!r} must be finite and >= 0 (m)")
    if problem.learn_goal and not goal_noise > 0:
        raise ValueError(f"goal_noise={goal_noise!r} must be > 0: the goal is learned")
    if not (noise > 0 or goal_noise > 0):
        raise ValueError(f"noise={noise!r} and goal_noise={goal_noise!r} explore nothing")
    return int(budget) // int(per_update)


def generator(rng) -> np.random.Generator:
    """``rng`` itself, or a new generator seeded by the integer ``rng``."""
    if isinstance(rng, np.random.Generator):
        return rng
    if integer(0).holds(rng):
        return np.random.default_rng(int(rng))
    raise ValueError(f"rng must be a numpy.random.Generator or an integer seed >= 0, got {rng!r}")


class Learner(abc.ABC):
    """A model-free learner of a :class:`~rcmskill.learning.problem.Problem`.

    Parameters
    ----------
    settings : the learner's settings dataclass, optional
        Default: its paper or project defaults (``Learner.Settings()``).
    **changes
        Fields of the settings to change (``PIBB(n_rollouts=40)``).

    Raises
    ------
    ValueError
        For a setting that breaks its rule (named).
    """

    #: The learner's name (``pi2``, ``pibb``, ``pi2_cma``, ``cma_es``).
    name: ClassVar[str]
    #: The settings dataclass.
    Settings: ClassVar[type]

    def __init__(self, settings=None, **changes) -> None:
        settings = self.Settings() if settings is None else settings
        if changes:
            settings = dataclasses.replace(settings, **changes)
        self.settings = check(settings, f"{type(self).__name__}.")
        self._validate()

    def _validate(self) -> None:  # noqa: B027 - a hook: most learners have nothing to add
        """Checks across settings (a rule of one field cannot see another)."""

    @property
    def batch(self) -> int:
        """Exploration rollouts per update (``K``): the settings' ``n_rollouts``."""
        return int(self.settings.n_rollouts)

    def run(
        self,
        problem,
        *,
        budget: int,
        noise: float,
        goal_noise: float | None = None,
        rng: np.random.Generator | int = 0,
        snapshots=(),
        callback: Callable[[int, int, float], None] | None = None,
    ) -> LearningResult:
        """Learn ``problem`` from its ``theta0`` with at most ``budget`` exploration rollouts.

        Parameters
        ----------
        problem : rcmskill.learning.problem.Problem
        budget : int
            Exploration rollouts; ``budget // batch`` updates.
        noise : float
            Initial exploration, in metres of forcing term (``problem.exploration(noise,
            goal_noise)``: ``h_t^T eps`` is about ``noise`` at every step).
        goal_noise : float, optional
            Initial exploration of the goal, m (> 0 where the task learns the goal; None: 0, the
            goal not explored).
        rng : numpy.random.Generator or int
            Every draw of the run (an int seeds a new generator).
        snapshots : sequence of int
            Updates whose rollouts are kept (negative counts from the end).
        callback : callable, optional
            ``callback(update, n_updates, mean_cost)`` after every update; an exception it
            raises stops the run (a newer request cancelling an older one).

        Returns
        -------
        LearningResult
            ``noise`` holds the exploration scale of each update (what it is, each learner
            says); ``extras`` the learner's own records.
        """
        rng = generator(rng)
        goal_noise = 0.0 if goal_noise is None else goal_noise
        n_updates = check_run(problem, budget, self.batch, noise, goal_noise, rng)
        state = self._start(problem, float(noise), float(goal_noise), rng)
        record = Recorder(problem, n_updates, snapshots)
        for u in range(n_updates):
            scale = self._scale(state, u)
            theta = self._ask(state, u, rng)
            rollout = problem.rollout(theta)
            mean_cost = self._tell(state, theta, rollout)
            record.update(mean_cost, rollout.X[0], rollout.X[1:], float(noise) * scale)
            if callback is not None:
                callback(u + 1, n_updates, mean_cost)
        return record.result(self._mean(state), self._extras(state))

    # -- what a learner supplies ----------------------------------------------------------
    @abc.abstractmethod
    def _start(self, problem, noise: float, goal_noise: float, rng) -> Any:
        """The state of a run."""

    @abc.abstractmethod
    def _ask(self, state, update: int, rng: np.random.Generator) -> np.ndarray:
        """The batch's parameters, shape (1 + K, n_params): row 0 the mean."""

    @abc.abstractmethod
    def _tell(self, state, theta: np.ndarray, rollout) -> float:
        """Update ``state`` from the batch's rollouts; return the mean's cost ``J``."""

    @abc.abstractmethod
    def _scale(self, state, update: int) -> float:
        """The exploration of this update, in units of the initial one."""

    @abc.abstractmethod
    def _mean(self, state) -> np.ndarray:
        """The current mean parameters, shape (n_params,)."""

    def _extras(self, state) -> dict:
        """Learner-specific records of a finished run."""
        return {}
