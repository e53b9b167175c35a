"""The learning tasks of sec. IV.B on the paper's skill (Figs. 6-9).

Fig. 6's task runs once with the paper's settings, beside its control (the same schedule and
draws, uniform weights); the new-RCM task runs with the ``quick`` profile's shorter schedule
(``conf/profile/quick.yaml``), the paper's settings otherwise.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill.core.geometry import closest_approach, distance_to_segment
from rcmskill.learning import tasks
from rcmskill.learning.costs import (
    Acceleration,
    LineDistance,
    PointDistance,
    TerminalGoal,
    ViaPoint,
)
from rcmskill.learning.pi2 import PI2, shape_noise
from rcmskill.learning.tasks import CostSettings
from rcmskill.pipeline.config import compose


def new_task(cfg, skill, goal, **kwargs):
    """The new-RCM task with ``cfg``'s settings (its port, task and cost weights)."""
    args = {"rcm_new": cfg.rcm.new, "start": skill.start, "goal": goal, "task": cfg.pi2.new}
    return tasks.new_problem(skill, costs=cfg.pi2, **{**args, **kwargs})


def rms_mm(X, reference):
    """RMS distance (mm) of a path from a reference path, at the same time step."""
    return 1e3 * float(np.sqrt(np.mean(np.sum((X - reference) ** 2, axis=-1))))


@pytest.fixture(scope="module")
def goal(cfg):
    return np.asarray(cfg.goal)


@pytest.fixture(scope="module")
def original(cfg, skill, goal):
    """Fig. 6 with the paper's settings: the disturbed task, the run, and its control.

    The control has the same exploration draws (its own generator, seeded alike) and the same
    schedule; it weighs every rollout equally, so it does not learn.
    """
    task = cfg.pi2.original
    problem = tasks.original_problem(
        skill, start=skill.start, goal=goal, task=task, costs=cfg.pi2, rng=np.random.default_rng(0)
    )
    run = tasks.learn(problem, rng=np.random.default_rng(1))
    control = tasks.learn(
        problem, learner=PI2(task, uniform=True), rng=np.random.default_rng(1), guard=False
    )
    return problem, run, control


@pytest.fixture(scope="module")
def quick():
    """The ``quick`` profile (Hydra composition of ``conf/``)."""
    return compose(["profile=quick"])


@pytest.fixture(scope="module")
def new_run(quick, skill, goal):
    return tasks.learn(new_task(quick, skill, goal), rng=np.random.default_rng(0))


# -- Fig. 6: the original RCM --------------------------------------------------------------------
def test_original_rcm_recovers_from_the_disturbance(cfg, original, goal):
    _, run, _ = original
    assert len(run.cost) == cfg.pi2.original.n_updates  # the paper's run
    d, _ = closest_approach(run.trajectory, cfg.rcm.original)
    assert d < 1e-3
    assert np.linalg.norm(run.trajectory[-1] - goal) < 1e-3
    assert run.final_cost < 0.2 * run.cost[0]
    # the disturbance was real: the first mean path missed the RCM by centimetres
    d0, _ = closest_approach(run.means[0], cfg.rcm.original)
    assert d0 > 5e-3 and d < 0.2 * d0


def test_learning_beats_the_control_run(original, skill):
    """The same schedule and draws weighed uniformly (no learning) end farther from the
    demonstrated path and at a higher cost: the improvement is PI2's weighting."""
    problem, run, control = original
    reference = skill.rollout(problem.x0, problem.goal).X[0]
    learned, unlearned = rms_mm(run.trajectory, reference), rms_mm(control.trajectory, reference)
    assert learned < 0.7 * unlearned
    assert learned < rms_mm(run.means[0], reference)  # nearer than where it started
    assert run.final_cost < 0.2 * control.final_cost


def test_the_spread_follows_the_exploration_schedule_whatever_learning_does(
    cfg, quick, original, new_run
):
    """Why the rollouts' spread is no evidence of learning.

    A rollout's deviation from the mean rollout is ``J eps`` (the path is affine in theta,
    :meth:`rcmskill.learning.problem.Problem.path_affine`): it does not depend on the mean at all.
    The spread is the exploration's, ``sigma_u = noise * noise_decay**u`` times a stationary random
    factor, in the learning run and in the control run alike (to rounding, with the same
    draws). Its last-to-first ratio is ``noise_decay**(n - 1)`` up to the scatter of one
    update's ``K = 10`` rollouts (some 10 %), averaged over 100 updates within 3 %; with the
    new-RCM task's ``K = 40``, within 5 % from single updates.
    """
    _, run, control = original
    task = cfg.pi2.original
    n = len(run.spread)
    np.testing.assert_allclose(run.spread, control.spread, rtol=1e-9)
    np.testing.assert_allclose(run.noise, task.noise * task.noise_decay ** np.arange(n))
    ratio = run.spread[-1] / run.spread[0] / task.noise_decay ** (n - 1)
    assert 0.8 < ratio < 1.25
    factor = run.spread / run.noise
    assert factor[-100:].mean() == pytest.approx(factor[:100].mean(), rel=0.03)
    decay, n = quick.pi2.new.noise_decay, len(new_run.spread)
    assert new_run.spread[-1] / new_run.spread[0] == pytest.approx(decay ** (n - 1), rel=0.05)


def test_the_original_problem_is_the_skill_disturbed(cfg, skill, goal, original):
    problem, _, _ = original
    task = cfg.pi2.original
    rng = np.random.default_rng(0)  # the draws of the fixture: first the shape, then the goal
    a = skill.dmp.scale(skill.start, goal)
    eps = shape_noise(skill.dmp, a, task.disturbance, rng, 1)[0]
    # held to the start (pi2.fix_start): no component that changes h(s_0)^T omega
    h0, r_inv = skill.dmp.basis[0], skill.dmp.centers**-2.0
    eps = eps - (r_inv * h0) * (eps @ h0)[:, None] / (h0 @ (r_inv * h0))
    goal0 = goal + task.goal_disturbance * rng.standard_normal(3)
    expected = np.r_[(skill.omega + eps).ravel(), goal0]
    np.testing.assert_allclose(problem.theta0, expected, rtol=0, atol=1e-15)
    omega0 = problem.theta0[: skill.omega.size].reshape(skill.omega.shape)
    np.testing.assert_allclose(h0 @ omega0.T, h0 @ skill.omega.T, atol=1e-12)  # the start held
    assert problem.learn_goal == task.learn_goal and problem.name == "original_rcm"
    np.testing.assert_array_equal(problem.goal, goal)  # the terminal cost's target
    kinds = [type(t) for t in problem.cost.terms]
    assert kinds == [LineDistance, Acceleration, TerminalGoal]  # no RCM term: the line does it
    line = problem.cost.terms[0]
    assert line.through is None and line.weight == cfg.pi2.eta1
    np.testing.assert_array_equal(line.start, skill.start)


# -- Figs. 7-9: the new RCM --------------------------------------------------------------------
def test_new_rcm_passes_the_new_port_and_ends_at_the_goal(quick, new_run, goal):
    d, _ = closest_approach(new_run.trajectory, quick.rcm.new)
    assert d < 1e-3
    assert np.linalg.norm(new_run.trajectory[-1] - goal) < 1e-3
    assert new_run.final_cost <= 0.1 * new_run.cost[0]
    # before learning the skill passed the old port, 9 cm away
    d0, _ = closest_approach(new_run.means[0], quick.rcm.new)
    assert d0 > 0.05


def test_new_rcm_path_keeps_to_the_line_through_the_port(quick, new_run, goal):
    # the d_X line broken at the port: start -> P_RCM_new -> goal; with K = 10 and lambda = 10
    # the early basis functions random-walked and the path strayed 5-9 cm from it
    X = new_run.trajectory
    port = np.asarray(quick.rcm.new)
    d = np.minimum(distance_to_segment(X, X[0], port), distance_to_segment(X, port, goal))
    assert d.max() < 0.02


def test_snapshots_hold_the_rollouts_of_the_asked_updates(quick, new_run):
    task = quick.pi2.new
    assert new_run.samples.shape == (5, task.n_rollouts, 1000, 3)
    n = task.n_updates
    np.testing.assert_array_equal(new_run.snapshot_updates, [u % n for u in task.snapshots])
    np.testing.assert_array_equal(new_run.snapshot_updates, [0, 10, 30, 100, n - 1])


def test_the_literal_rcm_reading_drags_the_path_into_the_port(cfg, skill, goal):
    task = dataclasses.replace(cfg.pi2.new, n_updates=150)
    problem = new_task(cfg, skill, goal, task=task, rcm_cost="per_step")
    assert isinstance(problem.cost.terms[-1], PointDistance)
    run = tasks.learn(problem, rng=np.random.default_rng(0))
    d, _ = closest_approach(run.trajectory, cfg.rcm.new)
    assert d < 1e-3
    assert np.linalg.norm(run.trajectory[-1] - goal) > 0.05


def test_the_same_seed_gives_the_same_numbers(cfg, skill, goal):
    problem = new_task(cfg, skill, goal, task=dataclasses.replace(cfg.pi2.new, n_updates=20))
    a, b, c = (tasks.learn(problem, rng=np.random.default_rng(s)) for s in (4, 4, 5))
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    np.testing.assert_array_equal(a.cost, b.cost)
    assert not np.array_equal(a.trajectory, c.trajectory)


# -- the cost of sec. IV.B ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def rollout(skill):
    rng = np.random.default_rng(2)
    omega = skill.omega + 0.01 * rng.standard_normal((4, *skill.omega.shape))
    return skill.dmp.rollout(omega, skill.goal, skill.start)


@pytest.mark.parametrize(
    ("rcm_cost", "line", "last"),
    [
        ("via", "via_rcm", ViaPoint(7.0, [-0.345, 0.4342, 0.2521], charge="end")),
        ("via_passage", "start_goal", ViaPoint(7.0, [-0.345, 0.4342, 0.2521], charge="closest")),
        ("per_step", "via_rcm", PointDistance(7.0, [-0.345, 0.4342, 0.2521])),
    ],
)
def test_make_cost_composes_the_terms_of_sec_iv_b(skill, goal, rollout, rcm_cost, line, last):
    rcm = np.array([-0.345, 0.4342, 0.2521])
    weights = CostSettings(eta1=2.0, eta2=3.0, eta3=7.0, sample_time=1e-3)
    cost = tasks.make_cost(
        skill.start,
        goal,
        rcm=rcm,
        rcm_cost=rcm_cost,
        line=line,
        terminal_weight=5.0,
        costs=weights,
    )
    through = rcm if line == "via_rcm" else None
    terms = (
        LineDistance(2.0, skill.start, goal, through),
        Acceleration(3.0, sample_time=1e-3),
        TerminalGoal(5.0, goal),
        last,
    )
    assert [type(t) for t in cost.terms] == [type(t) for t in terms]
    expected = sum(t(rollout) for t in terms)
    np.testing.assert_allclose(cost(rollout), expected, rtol=1e-12)
    no_rcm = tasks.make_cost(
        skill.start,
        goal,
        rcm=None,
        rcm_cost=rcm_cost,
        line="start_goal",
        terminal_weight=5.0,
        costs=weights,
        eta3=0.0,
    )
    assert len(no_rcm.terms) == 3


# -- settings refused by name ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"eta1": -1.0}, "eta1"),
        ({"eta2": np.nan}, "eta2"),
        ({"eta3": -5.0}, "eta3"),
        ({"terminal_weight": -1.0}, "terminal_weight"),
        ({"line": "curvy"}, "line='curvy' is invalid: it must be one of"),
        ({"line": "via_rcm", "rcm": None}, "via_rcm' needs the rcm"),
        ({"line": "start_goal", "rcm": None}, "eta3 > 0 needs the rcm"),
        ({"rcm_cost": "sometimes"}, "rcm_cost='sometimes' is invalid: it must be one of"),
    ],
)
def test_make_cost_refuses_bad_settings_by_name(cfg, skill, goal, changes, name):
    weights = {k: changes.pop(k) for k in ("eta1", "eta2", "eta3") if k in changes}
    args = {
        "rcm": np.asarray(cfg.rcm.new),
        "rcm_cost": cfg.pi2.new.rcm_cost,
        "line": cfg.pi2.new.line,
        "terminal_weight": cfg.pi2.new.terminal_weight,
        "costs": dataclasses.replace(CostSettings(), **weights),
        **changes,
    }
    with pytest.raises(ValueError, match=name):
        tasks.make_cost(skill.start, goal, **args)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"rcm_new": [2.0, 0.0]}, "rcm.new"),
        ({"rcm_new": [np.nan, 0.0, 0.5]}, "rcm.new"),
        ({"goal": [0.0, 3.0]}, "goal"),
        ({"start": [0.0, np.inf, 0.3]}, "start"),
        ({"rcm_cost": "sometimes"}, "rcm_cost"),
    ],
)
def test_new_problem_refuses_bad_points_by_name(cfg, skill, goal, kwargs, name):
    with pytest.raises(ValueError, match=name):
        new_task(cfg, skill, **{"goal": goal, **kwargs})


@pytest.mark.parametrize("name", ["disturbance", "goal_disturbance"])
@pytest.mark.parametrize("value", [-1.0, np.nan])
def test_original_problem_refuses_a_bad_disturbance(cfg, skill, goal, name, value):
    task = dataclasses.replace(cfg.pi2.original, **{name: value})
    with pytest.raises(ValueError, match=f"task.{name}="):
        tasks.original_problem(skill, start=skill.start, goal=goal, task=task, rng=0)


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"n_updates": 0}, "n_updates"),
        ({"n_rollouts": 1}, "n_rollouts"),
        ({"noise": -0.1}, "noise"),
        ({"lam": 0.0}, "lam"),
        ({"noise_decay": 1.5}, "noise_decay"),
        ({"goal_noise": -1.0}, "goal_noise"),
    ],
)
def test_a_task_refuses_bad_settings_by_name(cfg, skill, goal, changes, name):
    task = dataclasses.replace(cfg.pi2.new, **{"n_updates": 2, **changes})
    with pytest.raises(ValueError, match=f"task.{name}="):
        new_task(cfg, skill, goal, task=task)


def test_the_paper_tasks_need_no_settings(skill):
    """``new_problem(skill)`` and ``original_problem(skill)`` are the paper's tasks, and
    ``learn`` runs each with its own budget and exploration."""
    new = tasks.new_problem(skill)
    assert new.task == tasks.NewTask() and new.name == "new_rcm"
    np.testing.assert_array_equal(new.rcm, [-0.345, 0.4342, 0.2521])
    np.testing.assert_array_equal(new.x0, skill.start)
    short = tasks.new_problem(skill, task=tasks.NewTask(n_updates=2))
    result = tasks.learn(short, rng=0)
    assert result.total_rollouts == 2 * tasks.NewTask.n_rollouts
    original = tasks.original_problem(skill)
    assert original.task == tasks.OriginalTask() and original.learn_goal
