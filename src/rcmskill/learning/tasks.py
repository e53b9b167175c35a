"""The two learning tasks of sec. IV.B: the original RCM (Fig. 6) and the new RCM (Figs. 7-9).

``original_problem``: the demonstrated skill, with shape and goal disturbed by
noise, is relearnt under ``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t||``; the samples
converge back to the demonstrated path through P_RCM.

``new_problem``: the skill must pass a port it was never shown, P_RCM^new, under
``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t|| + eta_3 ||X - P_RCM^new||``; the goal
stays where it is. The eta_3 term is a via point: the distance at the closest
approach, booked with the terminal cost (``rcm_cost="via"``, the default) or at
the step of closest approach (``"via_passage"``); or the literal per-step
distance (``"per_step"``).

Both add the terminal cost ``w_T ||X_N - g||`` of eq. (11) and PI2's control
cost. Each task's settings (:class:`OriginalTask`, :class:`NewTask`) extend PI2's with the
task's budget, initial exploration and cost; :func:`learn` runs a task with them::

    problem = new_problem(skill)               # P_RCM_new, the paper's weights
    result = learn(problem, rng=0)             # PI2, K = 40, 600 updates
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ..core._settings import Rule, check, fraction, integer, nonnegative, positive, setting
from ..core.paper import P_RCM_NEW
from ..core.skill import Skill
from .base import Learner, generator
from .costs import Acceleration, Cost, LineDistance, PointDistance, TerminalGoal, ViaPoint
from .pi2 import PI2, PI2Settings, shape_noise
from .problem import Problem
from .result import LearningResult

__all__ = [
    "CostSettings",
    "Line",
    "NewTask",
    "OriginalTask",
    "RcmCost",
    "learn",
    "make_cost",
    "new_problem",
    "original_problem",
]


class RcmCost(enum.StrEnum):
    """The reading of the new-RCM term ``eta_3 ||X - P_RCM^new||``."""

    #: A via point: the distance at the closest approach, booked with the terminal cost.
    via = "via"
    #: A via point booked at the step of closest approach.
    via_passage = "via_passage"
    #: The literal reading: the distance at every step.
    per_step = "per_step"


class Line(enum.StrEnum):
    """The line of ``d_X``."""

    #: Start to goal (the paper's words).
    start_goal = "start_goal"
    #: Broken at the new RCM: start to RCM, RCM to goal (the RCM as a sub-goal).
    via_rcm = "via_rcm"


#: A list of update indices (negative counts from the end), at least one.
SNAPSHOTS = Rule(
    lambda v: len(v) >= 1 and all(integer().holds(u) for u in v), "a non-empty list of updates"
)


@dataclass
class CostSettings:
    """The cost weights of sec. IV.B, shared by both tasks.

    Attributes
    ----------
    control_weight : float
        ``r`` of the control cost ``1/2 omega^T R omega``, ``R = r diag((c_j a_d)^2)``.
    fix_start : bool
        Hold ``h(s_0)^T omega``: no jump at the start (every learner keeps it).
    eta1, eta2, eta3 : float
        Weights of ``||d_X||``, ``||Xdd||`` (m/s^2) and the RCM term.
    sample_time : float
        Seconds one sample stands for in the acceleration's units: a nominal time base
        (1000 samples read as 1 s; :class:`rcmskill.learning.costs.Acceleration`), not the
        demonstrations' rate nor the robot's.
    """

    control_weight: float = setting(1.0, rule=nonnegative)
    fix_start: bool = True
    eta1: float = setting(1e6, rule=nonnegative)
    eta2: float = setting(1e3, rule=nonnegative)
    eta3: float = setting(1e10, rule=nonnegative)
    sample_time: float = setting(1e-3, rule=positive)


@dataclass
class OriginalTask(PI2Settings):
    """Fig. 6's task: PI2's settings (:class:`~rcmskill.learning.pi2.PI2Settings`) and the task's.

    A small, slowly decaying exploration: the task is to settle back onto the demonstrated
    path. Shape and goal are learned together (the paper's extension), the goal with a small
    exploration: a goal perturbation translates the whole path of this stiff DMP.

    Attributes
    ----------
    n_updates : int
        Updates (of ``n_rollouts`` each).
    noise : float
        Initial exploration, m of forcing term.
    learn_goal : bool
        Learn the goal too.
    goal_noise : float
        Initial exploration of the goal, m.
    disturbance, goal_disturbance : float
        Noise on the initial omega (m of forcing term) and goal (m).
    terminal_weight : float
        ``w_T`` of the terminal cost ``w_T ||X_N - g||``.
    snapshots : list of int
        Updates whose rollouts are kept (negative counts from the end; those beyond a shorter
        run are dropped, and at least one must lie within it).
    """

    n_updates: int = setting(600, rule=integer(1, 10_000_000))
    noise: float = setting(0.003, rule=positive)
    learn_goal: bool = True
    goal_noise: float = setting(3e-4, rule=nonnegative)
    disturbance: float = setting(0.005, rule=nonnegative)
    goal_disturbance: float = setting(0.005, rule=nonnegative)
    terminal_weight: float = setting(1e9, rule=nonnegative)
    snapshots: list[int] = setting(factory=lambda: [0, 10, 30, 100, -1], rule=SNAPSHOTS)


@dataclass
class NewTask(PI2Settings):
    """Figs. 7-9's task: PI2's settings and the task's.

    More rollouts and a lower ``lam`` than PI2's defaults (the original task's): each update
    then averages many rollouts instead of copying the best one, so the exploration of the early
    basis functions, which the via point's cost does not judge, averages out instead of
    random-walking (chosen on the tuning seeds 0-3, docs/method.md).

    Attributes
    ----------
    n_updates, noise, learn_goal, goal_noise, terminal_weight, snapshots
        As in :class:`OriginalTask`.
    rcm_cost : RcmCost
        The reading of the eta_3 term.
    line : Line
        The line of ``d_X``.
    """

    n_rollouts: int = setting(40, rule=integer(2, 100_000))
    lam: float = setting(3.0, rule=positive)
    noise_decay: float = setting(0.993, rule=fraction)
    n_updates: int = setting(600, rule=integer(1, 10_000_000))
    noise: float = setting(0.02, rule=positive)
    learn_goal: bool = False
    goal_noise: float = setting(3e-4, rule=nonnegative)
    rcm_cost: RcmCost = RcmCost.via
    line: Line = Line.via_rcm
    terminal_weight: float = setting(1e10, rule=nonnegative)
    snapshots: list[int] = setting(factory=lambda: [0, 10, 30, 100, -1], rule=SNAPSHOTS)


def _point(value, name: str) -> np.ndarray:
    p = np.asarray(value, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be a finite point [x, y, z] in metres, got {value!r}")
    return p


def make_cost(
    x0: np.ndarray,
    goal: np.ndarray,
    *,
    rcm: np.ndarray | None = None,
    rcm_cost: RcmCost | str,
    line: Line | str,
    terminal_weight: float,
    costs: CostSettings | None = None,
    eta3: float | None = None,
) -> Cost:
    """The cost of sec. IV.B as composable terms.

    Parameters
    ----------
    x0, goal : ndarray, shape (3,)
        Start and end of the line of ``d_X``; ``goal`` is also the terminal target.
    rcm : ndarray, shape (3,), optional
        The point of the eta_3 term (needed when ``eta3 > 0`` or ``line="via_rcm"``).
    rcm_cost : RcmCost
    line : Line
        The line of ``d_X``: start to goal (the paper's words), or broken at ``rcm``.
    terminal_weight : float
        ``w_T`` of the terminal cost.
    costs : CostSettings, optional
        ``eta1``, ``eta2`` (m/s^2), ``eta3`` and ``sample_time``; default the paper's.
    eta3 : float, optional
        Overrides ``costs.eta3`` (0: no RCM term, the original task).

    Returns
    -------
    Cost
    """
    c = check(CostSettings() if costs is None else costs, "costs.")
    eta3 = c.eta3 if eta3 is None else eta3
    for name, value in (("eta3", eta3), ("terminal_weight", terminal_weight)):
        if not nonnegative.holds(value):
            raise ValueError(f"{name}={value!r} is invalid: it must be {nonnegative.need}")
    if line not in tuple(Line):
        raise ValueError(f"line={line!r} is invalid: it must be one of {list(Line)}")
    if rcm_cost not in tuple(RcmCost):
        raise ValueError(f"rcm_cost={rcm_cost!r} is invalid: it must be one of {list(RcmCost)}")
    if line == "via_rcm" and rcm is None:
        raise ValueError("line='via_rcm' needs the rcm point")
    terms = [
        LineDistance(c.eta1, x0, goal, rcm if line == "via_rcm" else None),
        Acceleration(c.eta2, sample_time=c.sample_time),
        TerminalGoal(terminal_weight, goal),
    ]
    if eta3 > 0:
        if rcm is None:
            raise ValueError("eta3 > 0 needs the rcm point")
        if rcm_cost == "via":
            terms.append(ViaPoint(eta3, rcm, charge="end"))
        elif rcm_cost == "via_passage":
            terms.append(ViaPoint(eta3, rcm, charge="closest"))
        else:
            terms.append(PointDistance(eta3, rcm))
    return Cost(tuple(terms))


def original_problem(
    skill: Skill,
    *,
    start=None,
    goal=None,
    task: OriginalTask | None = None,
    costs: CostSettings | None = None,
    rng: np.random.Generator | int = 0,
) -> Problem:
    """Fig. 6's task: relearn the demonstrated skill from a disturbed shape and goal.

    ``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t||`` with d_X the distance to the start-goal line, plus
    the terminal cost; the start-goal line through P_RCM does the work of the RCM.

    Parameters
    ----------
    skill : Skill
        The demonstrated skill (its ``omega`` is the undisturbed shape).
    start, goal : array_like, shape (3,), optional
        Default: the skill's own.
    task : OriginalTask, optional
        ``disturbance`` (m of forcing term, the noise on the initial ``omega``, held to the
        start with ``costs.fix_start``), ``goal_disturbance`` (m, on the initial goal),
        ``learn_goal``, ``terminal_weight``; default the paper's.
    costs : CostSettings, optional
        The cost weights; default the paper's.
    rng : numpy.random.Generator or int
        Draws the disturbance (first the shape's, then the goal's).

    Returns
    -------
    Problem
        ``theta0`` is the disturbed omega (and goal, where the goal is learned); ``task`` the
        settings it was made with.
    """
    task = check(OriginalTask() if task is None else task, "task.")
    costs = check(CostSettings() if costs is None else costs, "costs.")
    rng = generator(rng)
    x0 = _point(skill.start if start is None else start, "start")
    goal = _point(skill.goal if goal is None else goal, "goal")
    a = skill.dmp.scale(x0, goal)
    eps = shape_noise(skill.dmp, a, task.disturbance, rng, 1)[0]
    if costs.fix_start:
        # the disturbance keeps the start too (as the learners' exploration does): a change of
        # h(s_0)^T omega is a jump at the start that a learner holding it could never undo
        h0, r_inv = skill.dmp.basis[0], skill.dmp.centers**-2.0
        eps = eps - (r_inv * h0) * (eps @ h0)[:, None] / (h0 @ (r_inv * h0))
    omega0 = skill.omega + eps
    goal0 = goal + task.goal_disturbance * rng.standard_normal(3)
    cost = make_cost(
        x0,
        goal,
        rcm_cost=RcmCost.via,
        line=Line.start_goal,
        terminal_weight=task.terminal_weight,
        costs=costs,
        eta3=0.0,
    )
    theta0 = np.r_[omega0.ravel(), goal0] if task.learn_goal else omega0.ravel()
    return Problem(
        "original_rcm",
        skill.dmp,
        cost,
        x0,
        goal,
        a,
        theta0,
        learn_goal=bool(task.learn_goal),
        control_weight=costs.control_weight,
        fix_start=costs.fix_start,
        task=task,
    )


def new_problem(
    skill: Skill,
    *,
    rcm_new=P_RCM_NEW,
    start=None,
    goal=None,
    task: NewTask | None = None,
    costs: CostSettings | None = None,
    rcm_cost: RcmCost | str | None = None,
) -> Problem:
    """Figs. 7-9's task: pass P_RCM^new, never demonstrated; the goal stays.

    ``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t|| + eta_3 ||X - P_RCM^new||`` plus the terminal cost;
    learning starts from the demonstrated skill.

    Parameters
    ----------
    skill : Skill
    rcm_new : array_like, shape (3,)
        The new port; default the paper's P_RCM_new.
    start, goal : array_like, shape (3,), optional
        Default: the skill's own.
    task : NewTask, optional
        ``rcm_cost`` (the reading of the eta_3 term), ``line`` (``via_rcm``: d_X to the line
        broken at the new RCM; ``start_goal``: the paper's words), ``learn_goal``,
        ``terminal_weight``; default the project's.
    costs : CostSettings, optional
        The cost weights; default the paper's.
    rcm_cost : RcmCost, optional
        Overrides ``task.rcm_cost`` (Fig. 9 runs the literal ``per_step`` reading beside).

    Returns
    -------
    Problem
    """
    task = check(NewTask() if task is None else task, "task.")
    costs = check(CostSettings() if costs is None else costs, "costs.")
    x0 = _point(skill.start if start is None else start, "start")
    goal = _point(skill.goal if goal is None else goal, "goal")
    rcm_new = _point(rcm_new, "rcm.new")
    cost = make_cost(
        x0,
        goal,
        rcm=rcm_new,
        rcm_cost=task.rcm_cost if rcm_cost is None else rcm_cost,
        line=task.line,
        terminal_weight=task.terminal_weight,
        costs=costs,
    )
    theta0 = np.r_[skill.omega.ravel(), goal] if task.learn_goal else skill.omega.ravel()
    return Problem(
        "new_rcm",
        skill.dmp,
        cost,
        x0,
        goal,
        skill.dmp.scale(x0, goal),
        theta0,
        learn_goal=bool(task.learn_goal),
        control_weight=costs.control_weight,
        fix_start=costs.fix_start,
        rcm=rcm_new,
        task=task,
    )


def learn(
    problem: Problem,
    *,
    learner: Learner | None = None,
    rng: np.random.Generator | int = 0,
    callback=None,
    guard: bool = True,
) -> LearningResult:
    """Learn a task with its own settings (``problem.task``): by default the paper's PI2.

    The budget is ``task.n_updates * task.n_rollouts`` exploration rollouts, the initial
    exploration ``task.noise`` (and ``task.goal_noise``), the snapshots ``task.snapshots``;
    PI2 takes the task's ``n_rollouts``, ``lam``, ``noise_decay`` and ``n_reuse``, another
    learner its own settings.

    Parameters
    ----------
    problem : Problem
        Made by :func:`new_problem` or :func:`original_problem` (or with a ``task``).
    learner : Learner, optional
        Default ``PI2(problem.task)``.
    rng : numpy.random.Generator or int
        Every draw of the run.
    callback : callable, optional
        See :meth:`~rcmskill.learning.base.Learner.run`.
    guard : bool
        See :meth:`~rcmskill.learning.base.Learner.run`; a control run that is not meant to
        learn (uniform weights) runs without it, which would otherwise keep its best mean.

    Returns
    -------
    LearningResult
    """
    task = problem.task
    if task is None:
        raise ValueError(
            "problem has no task settings: make it with new_problem or original_problem"
        )
    learner = PI2(task) if learner is None else learner
    return learner.run(
        problem,
        budget=int(task.n_updates) * int(task.n_rollouts),
        noise=task.noise,
        goal_noise=task.goal_noise,
        rng=rng,
        snapshots=tuple(task.snapshots),
        callback=callback,
        guard=guard,
    )
