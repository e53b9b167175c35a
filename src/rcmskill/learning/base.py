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
- ``_tell``: the update from the batch's rollouts; returns the mean's cost ``J`` and the
  exploration rollouts' costs.

The learning curve is therefore the same quantity for every learner: the cost of the noise-free
mean before each update against the exploration rollouts used before it (the mean's own rollout
is a measurement and is not counted).

The guard
---------
A learner that runs long can break down numerically: CMA-ES's covariance reaches a condition
number where its own arithmetic fails, a mean becomes non-finite, an update lands far above
what the learner had. The loop watches every update, at no extra rollout (the mean's cost comes
with each batch), and keeps the best mean so far with the state it was explored from:

- the **noise of one update** is ``max_k |J_k - J|`` over its exploration rollouts ``J_k``
  around the mean's ``J``: the most one exploration step changed the cost by (an update moves
  the mean by a weighted average of those steps). The median was tried first: the paper's PI2
  rose above it on the original-RCM task (Fig. 6's run, 2 updates of 1,000), PI2-CMA and
  CMA-ES within 10,000 rollouts on both tasks; above this one only PI2-CMA does, on the
  original-RCM task, where its unguarded mean drifts up by some 2 % after its best;
- a mean that is not finite (checked after every update), or whose cost is not finite or
  **rises** above the best so far by more than
  :data:`RISE` noises of one update at the best, is **rolled back**: the learner returns to the
  best mean, PI-BB, PI2-CMA and CMA-ES also to the covariance they had there (PI2's
  exploration follows its schedule, ``noise * noise_decay**update``); its batch is spent,
  and the curve shows the best mean for that update; after :data:`MAX_ROLLBACKS` roll-backs
  in a row without a new best the run **stops** early (``extras["stopped"]``);
- a learner's own **breakdown** signals (:meth:`Learner._breakdown`: pycma's ``tolconditioncov``
  and the like) **restart** it in place (:meth:`Learner._restart`), keeping its mean;
- the final mean is the last one unless it rose the same way, when it is the best.

So the reported curve never rises above its best mean so far by more than one update's noise
(``extras["update_noise"]`` per update; ``extras["guard"]`` lists what the guard did). A run in
which the guard never acts is the unguarded run, draw for draw.
"""

from __future__ import annotations

import abc
import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from ..core._settings import check, integer, nonnegative
from .result import LearningResult, Recorder

__all__ = ["MAX_ROLLBACKS", "RISE", "Learner", "check_run", "generator", "update_noise"]

#: A mean whose cost rises above the best so far by more than this many noises of one update
#: (at the best) is rolled back.
RISE = 1.0
#: Roll-backs in a row without a new best mean, after which a run stops.
MAX_ROLLBACKS = 20


def update_noise(mean_cost: float, costs: np.ndarray) -> float:
    """The noise of one update: ``max_k |J_k - J|`` (inf where a cost is not finite)."""
    costs = np.asarray(costs, dtype=float)
    if not (np.isfinite(mean_cost) and np.all(np.isfinite(costs))) or len(costs) == 0:
        return np.inf
    return float(np.max(np.abs(costs - mean_cost)))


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
        guard: bool = True,
    ) -> LearningResult:
        """Learn ``problem`` from its ``theta0`` with at most ``budget`` exploration rollouts.

        Parameters
        ----------
        problem : rcmskill.learning.problem.Problem
        budget : int
            Exploration rollouts; ``budget // batch`` updates.
        noise : float
            Initial exploration, in metres of forcing term (``problem.exploration(noise,
            goal_noise)``; ``h_t^T eps`` is 0.1-0.8 times ``noise``, smaller later in the
            movement: :mod:`rcmskill.learning.pi2`).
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
        guard : bool
            Watch for breakdowns and roll back or restart (module docstring); False runs the
            learner unguarded (to see what the guard prevents).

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
        best = None  # (J, noise of its update, the state it was explored from, path, theta)
        noises, events, rollbacks, stopped = [], [], 0, None
        for u in range(n_updates):
            scale = self._scale(state, u)
            before = self._snapshot(state) if guard else None
            theta = self._ask(state, u, rng)
            rollout = problem.rollout(theta)
            mean_cost, costs = self._tell(state, theta, rollout)
            noises.append(update_noise(mean_cost, costs))
            spent = record.used + len(theta) - 1
            if guard and best is not None and not mean_cost <= best[0] + RISE * best[1]:
                # the mean this update started from is worse than the best by more than the
                # noise: back to the best and its exploration; this batch is spent
                why = "nonfinite" if not np.isfinite(mean_cost) else "rise"
                self._restore(state, best[2])
                rollbacks += 1
                events.append({"update": u, "rollouts": spent, "event": why, "action": "rollback"})
                record.update(best[0], best[3], rollout.X[1:], float(noise) * scale)
                noises[-1] = best[1]
                if rollbacks > MAX_ROLLBACKS:
                    stopped = {"update": u, "rollouts": spent, "reason": f"{why} x {rollbacks}"}
                    break
            else:
                if guard and np.isfinite(mean_cost) and (best is None or mean_cost < best[0]):
                    best = (float(mean_cost), noises[-1], before, rollout.X[0].copy(), theta[0])
                    rollbacks = 0
                record.update(mean_cost, rollout.X[0], rollout.X[1:], float(noise) * scale)
                signals = self._breakdown(state) if guard else []
                if guard and best is not None and not np.all(np.isfinite(self._mean(state))):
                    # a non-finite proposal: back to the best before it is ever rolled out
                    self._restore(state, best[2])
                    rollbacks += 1
                    events.append(
                        {"update": u, "rollouts": spent, "event": "nonfinite",
                         "action": "rollback"}
                    )  # fmt: skip
                elif signals:
                    self._restart(state, signals)
                    events.append(
                        {"update": u, "rollouts": spent, "event": "+".join(signals),
                         "action": "restart"}
                    )  # fmt: skip
            if callback is not None:
                callback(u + 1, n_updates, float(record.cost[-1]))
        final = self._mean(state)
        if guard and best is not None:
            final_cost = float(problem.costs(final[None], problem.rollout(final[None]))[0])
            if not final_cost <= best[0] + RISE * best[1]:
                events.append(
                    {"update": len(record.cost), "rollouts": record.used,
                     "event": "nonfinite" if not np.isfinite(final_cost) else "rise",
                     "action": "final mean: the best"}
                )  # fmt: skip
                final = np.array(best[4])
        extras = self._extras(state)
        extras.update(update_noise=np.asarray(noises), guard=events, stopped=stopped)
        return record.result(final, extras)

    # -- what a learner supplies ----------------------------------------------------------
    @abc.abstractmethod
    def _start(self, problem, noise: float, goal_noise: float, rng) -> Any:
        """The state of a run."""

    @abc.abstractmethod
    def _ask(self, state, update: int, rng: np.random.Generator) -> np.ndarray:
        """The batch's parameters, shape (1 + K, n_params): row 0 the mean."""

    @abc.abstractmethod
    def _tell(self, state, theta: np.ndarray, rollout) -> tuple[float, np.ndarray]:
        """Update ``state`` from the batch's rollouts; return the mean's cost ``J`` and the
        exploration rollouts' costs ``J_k`` (K,) (for the noise of the update)."""

    @abc.abstractmethod
    def _scale(self, state, update: int) -> float:
        """The exploration of this update, in units of the initial one."""

    @abc.abstractmethod
    def _mean(self, state) -> np.ndarray:
        """The current mean parameters, shape (n_params,)."""

    def _extras(self, state) -> dict:
        """Learner-specific records of a finished run."""
        return {}

    # -- what the guard needs ---------------------------------------------------------------
    @abc.abstractmethod
    def _snapshot(self, state) -> Any:
        """What :meth:`_restore` needs to go back to this mean and its exploration."""

    @abc.abstractmethod
    def _restore(self, state, snapshot) -> None:
        """Go back to a :meth:`_snapshot` (the next ``_ask`` explores around its mean)."""

    def _breakdown(self, state) -> list[str]:
        """Signals of a numerical breakdown of the learner's own state (none by default)."""
        return []

    def _restart(self, state, signals: list[str]) -> None:  # noqa: B027 - only CMA-ES restarts
        """Restart after :meth:`_breakdown` signalled, keeping the mean."""
