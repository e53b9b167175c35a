"""The two learning tasks of sec. IV.B: the original RCM (Fig. 6) and the new RCM (Figs. 7-9).

``original_rcm``: the demonstrated skill, with shape and goal disturbed by
noise, is relearnt under ``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t||``; the samples
converge back to the demonstrated path through P_RCM.

``new_rcm``: the skill must pass a port it was never shown, P_RCM^new, under
``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t|| + eta_3 ||X - P_RCM^new||``; the goal
stays where it is. The eta_3 term is a via point: the distance at the closest
approach, booked with the terminal cost (``rcm_cost="via"``, the default) or at
the step of closest approach (``"via_passage"``); or the literal per-step
distance (``"per_step"``).

Both add the terminal cost ``w_T ||X_N - g||`` of eq. (11) and PI2's control
cost.
"""

from __future__ import annotations

import numpy as np

from . import paper
from .costs import Acceleration, Cost, LineDistance, PointDistance, TerminalGoal, ViaPoint
from .pi2 import PI2, LearningResult, shape_noise
from .skill import Skill

__all__ = ["check_reach", "make_cost", "new_rcm", "original_rcm"]

RCM_COSTS = ("via", "via_passage", "per_step")
LINES = ("start_goal", "via_rcm")

#: PI2 settings of the original-RCM task (Fig. 6): a small, slowly decaying exploration,
#: since the task is to settle back onto the demonstrated path; shape and goal learned
#: together (the paper's extension), the goal with a small exploration: a goal perturbation
#: translates the whole path of this stiff DMP (README).
ORIGINAL_PI2 = {"noise": 0.003, "noise_decay": 0.995, "learn_goal": True, "goal_noise": 3e-4}
#: PI2 settings of the new-RCM task (Figs. 7-9): the path must move some 9 cm. With the
#: via point's cost dominating every step's cost-to-go, K = 10 and lambda = 10 make each update
#: nearly a copy of one rollout, and the early basis functions random-walk; K = 40 rollouts with
#: lambda = 3 average that exploration out (README, "Reading of the paper").
NEW_PI2 = {
    "noise": 0.02,
    "noise_decay": 0.993,
    "learn_goal": False,
    "goal_noise": 3e-4,
    "n_rollouts": 40,
    "lam": 3.0,
}


def check_reach(point, name: str, reach: float = paper.REACH) -> np.ndarray:
    """Refuse a point the robot cannot reach.

    Parameters
    ----------
    point : array_like, shape (3,)
    name : str
        The setting's name, for the message.
    reach : float
        Largest distance from the robot base, metres.

    Returns
    -------
    ndarray, shape (3,)
    """
    p = np.asarray(point, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be a finite point [x, y, z] in metres, got {point!r}")
    dist = float(np.linalg.norm(p))
    if dist > reach:
        raise ValueError(
            f"{name}={p.tolist()} is {dist:.3f} m from the robot base, farther than its "
            f"reach of {reach:.3f} m"
        )
    return p


def make_cost(
    x0: np.ndarray,
    goal: np.ndarray,
    *,
    eta1: float = paper.ETA[0],
    eta2: float = paper.ETA[1],
    eta3: float = 0.0,
    rcm: np.ndarray | None = None,
    rcm_cost: str = "via",
    line: str = "start_goal",
    terminal_weight: float = 1e9,
    sample_time: float = 1.0 / paper.RATE_HZ,
) -> Cost:
    """The cost of sec. IV.B as composable terms.

    Parameters
    ----------
    x0, goal : ndarray, shape (3,)
        Start and end of the line of ``d_X``; ``goal`` is also the terminal target.
    eta1, eta2, eta3 : float
        Weights of ``||d_X||``, ``||Xdd||`` (m/s^2) and the RCM term; all >= 0.
    rcm : ndarray, shape (3,), optional
        The point of the eta_3 term (needed when ``eta3 > 0``).
    rcm_cost : {"via", "via_passage", "per_step"}
    line : {"start_goal", "via_rcm"}
        The line of ``d_X``: start to goal (the paper's words), or broken at
        ``rcm`` (the RCM as a sub-goal: start to RCM, RCM to goal).
    terminal_weight : float
        ``w_T`` of the terminal cost.
    sample_time : float
        Seconds per sample (for the acceleration's units).

    Returns
    -------
    Cost
    """
    for name, value in (("eta1", eta1), ("eta2", eta2), ("eta3", eta3)):
        if not (np.isfinite(value) and value >= 0):
            raise ValueError(f"cost weight {name}={value!r} must be finite and >= 0")
    if not (np.isfinite(terminal_weight) and terminal_weight >= 0):
        raise ValueError(f"terminal_weight={terminal_weight!r} must be finite and >= 0")
    if line not in LINES:
        raise ValueError(f"line must be one of {LINES}, got {line!r}")
    if line == "via_rcm" and rcm is None:
        raise ValueError("line='via_rcm' needs the rcm point")
    terms = [
        LineDistance(eta1, x0, goal, rcm if line == "via_rcm" else None),
        Acceleration(eta2, sample_time=sample_time),
        TerminalGoal(terminal_weight, goal),
    ]
    if eta3 > 0:
        if rcm is None:
            raise ValueError("eta3 > 0 needs the rcm point")
        if rcm_cost == "via":
            terms.append(ViaPoint(eta3, rcm, charge="end"))
        elif rcm_cost == "via_passage":
            terms.append(ViaPoint(eta3, rcm, charge="closest"))
        elif rcm_cost == "per_step":
            terms.append(PointDistance(eta3, rcm))
        else:
            raise ValueError(f"rcm_cost must be one of {RCM_COSTS}, got {rcm_cost!r}")
    return Cost(tuple(terms))


def _learn(skill, x0, goal, omega0, goal0, cost, n_updates, pi2, seed, snapshots, tol):
    learner = PI2(skill.dmp, cost, x0, **pi2)
    return learner.run(omega0, goal0, n_updates, seed=seed, snapshots=snapshots, tol=tol)


def original_rcm(
    skill: Skill,
    *,
    x0,
    goal,
    rcm=paper.P_RCM,
    eta1: float = paper.ETA[0],
    eta2: float = paper.ETA[1],
    terminal_weight: float = 1e9,
    disturbance: float = 0.005,
    goal_disturbance: float = 0.005,
    n_updates: int = 600,
    seed: int | np.random.Generator = 0,
    snapshots=(0, 10, 30, 100, -1),
    tol: float | None = None,
    sample_time: float = 1.0 / paper.RATE_HZ,
    reach: float = paper.REACH,
    **pi2,
) -> LearningResult:
    """Fig. 6: relearn the demonstrated skill from a disturbed shape and goal.

    Parameters
    ----------
    skill : Skill
        The demonstrated skill (its ``omega`` is the undisturbed shape).
    x0, goal : array_like, shape (3,)
        Start and goal of the movement.
    rcm : array_like, shape (3,)
        The original RCM (checked for reach; the cost does not name it: the
        start-goal line through it does the work).
    eta1, eta2, terminal_weight : float
        Cost weights.
    disturbance : float
        Standard deviation (m of forcing term) of the noise on the initial ``omega``.
    goal_disturbance : float
        Standard deviation (m) of the noise on the initial goal.
    n_updates, seed, snapshots, tol
        As in :meth:`rcmskill.pi2.PI2.run`; one generator draws the
        disturbance and then every exploration.
    sample_time, reach : float
    **pi2
        Settings of :class:`rcmskill.pi2.PI2` (``noise``, ``n_rollouts``, ...), over
        :data:`ORIGINAL_PI2`.

    Returns
    -------
    LearningResult
        ``extras`` holds the disturbed start ``omega0`` and ``goal0``.
    """
    x0, goal = check_reach(x0, "start", reach), check_reach(goal, "goal", reach)
    check_reach(rcm, "rcm.original", reach)
    for name, value in (("disturbance", disturbance), ("goal_disturbance", goal_disturbance)):
        if not (np.isfinite(value) and value >= 0):
            raise ValueError(f"{name}={value!r} must be finite and >= 0")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    a = skill.dmp.scale(x0, goal)
    omega0 = skill.omega + shape_noise(skill.dmp, a, disturbance, rng, 1)[0]
    goal0 = goal + goal_disturbance * rng.standard_normal(3)
    cost = make_cost(
        x0, goal, eta1=eta1, eta2=eta2, terminal_weight=terminal_weight, sample_time=sample_time
    )
    pi2 = {**ORIGINAL_PI2, "scale": a, **pi2}
    result = _learn(skill, x0, goal, omega0, goal0, cost, n_updates, pi2, rng, snapshots, tol)
    result.extras.update(omega0=omega0, goal0=goal0)
    return result


def new_rcm(
    skill: Skill,
    *,
    x0,
    goal,
    rcm_new=paper.P_RCM_NEW,
    eta1: float = paper.ETA[0],
    eta2: float = paper.ETA[1],
    eta3: float = paper.ETA[2],
    rcm_cost: str = "via",
    line: str = "via_rcm",
    terminal_weight: float = 1e10,
    n_updates: int = 600,
    seed: int | np.random.Generator = 0,
    snapshots=(0, 10, 30, 100, -1),
    tol: float | None = None,
    sample_time: float = 1.0 / paper.RATE_HZ,
    reach: float = paper.REACH,
    **pi2,
) -> LearningResult:
    """Figs. 7-9: adapt the skill to pass P_RCM^new, never demonstrated; the goal stays.

    Parameters
    ----------
    skill : Skill
    x0, goal : array_like, shape (3,)
    rcm_new : array_like, shape (3,)
        The new port.
    eta1, eta2, eta3, terminal_weight : float
        Cost weights (eta3 on the RCM term).
    rcm_cost : {"via", "via_passage", "per_step"}
        Reading of the eta_3 term.
    line : {"via_rcm", "start_goal"}
        The line of ``d_X``: broken at the new RCM (the default: the RCM as a
        sub-goal, so that the tip is inserted straight from the port to the
        goal), or the paper's start-goal line.
    n_updates, seed, snapshots, tol, sample_time, reach, **pi2
        As in :func:`original_rcm`, over :data:`NEW_PI2`; the goal is not learned
        unless ``learn_goal=True`` is passed.

    Returns
    -------
    LearningResult
    """
    x0, goal = check_reach(x0, "start", reach), check_reach(goal, "goal", reach)
    rcm_new = check_reach(rcm_new, "rcm.new", reach)
    cost = make_cost(
        x0,
        goal,
        eta1=eta1,
        eta2=eta2,
        eta3=eta3,
        rcm=rcm_new,
        rcm_cost=rcm_cost,
        line=line,
        terminal_weight=terminal_weight,
        sample_time=sample_time,
    )
    pi2 = {**NEW_PI2, "scale": skill.dmp.scale(x0, goal), **pi2}
    return _learn(skill, x0, goal, skill.omega, goal, cost, n_updates, pi2, seed, snapshots, tol)
