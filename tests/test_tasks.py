"""The learning tasks of sec. IV.B with the paper's parameters (Figs. 6-9)."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill import paper, tasks
from rcmskill.geometry import closest_approach, distance_to_segment


@pytest.fixture(scope="module", params=[0, 1, 2])
def new_run(request, skill):
    return tasks.new_rcm(skill, x0=skill.start, goal=paper.default_goal(), seed=request.param)


@pytest.fixture(scope="module", params=[0, 1, 2])
def original_run(request, skill):
    return tasks.original_rcm(skill, x0=skill.start, goal=paper.default_goal(), seed=request.param)


def test_new_rcm_passes_the_new_port_and_ends_at_the_goal(new_run):
    d, _ = closest_approach(new_run.trajectory, paper.P_RCM_NEW)
    assert d < 1e-3
    assert np.linalg.norm(new_run.trajectory[-1] - paper.default_goal()) < 1e-3
    assert new_run.cost[-1] <= 0.1 * new_run.cost[0]
    # before learning the skill passed the old port, 9 cm away
    d0, _ = closest_approach(new_run.means[0], paper.P_RCM_NEW)
    assert d0 > 0.05


def test_new_rcm_path_keeps_to_the_line_through_the_port(new_run):
    # the d_X line broken at the port: start -> P_RCM_new -> goal; with K = 10 and lambda = 10
    # the early basis functions random-walked and the path strayed 5-9 cm from it
    start, goal = new_run.trajectory[0], paper.default_goal()
    X = new_run.trajectory
    d = np.minimum(
        distance_to_segment(X, start, paper.P_RCM_NEW),
        distance_to_segment(X, paper.P_RCM_NEW, goal),
    )
    assert d.max() < 0.02


def test_original_rcm_recovers_from_the_disturbance(original_run):
    d, _ = closest_approach(original_run.trajectory, paper.P_RCM)
    assert d < 1e-3
    assert np.linalg.norm(original_run.trajectory[-1] - paper.default_goal()) < 1e-3
    assert original_run.spread[-1] <= 0.1 * original_run.spread[0]
    # the disturbance was real: the first mean path missed the RCM
    d0, _ = closest_approach(original_run.means[0], paper.P_RCM)
    assert d0 > d


def test_snapshots_hold_the_rollouts_of_the_asked_updates(new_run):
    assert new_run.samples.shape == (5, 40, 1000, 3)  # K = 40 in the new-RCM task
    np.testing.assert_array_equal(new_run.snapshot_updates, [0, 10, 30, 100, 599])


def test_the_literal_rcm_reading_drags_the_path_into_the_port(skill):
    run = tasks.new_rcm(
        skill, x0=skill.start, goal=paper.default_goal(), rcm_cost="per_step", n_updates=150, seed=0
    )
    d, _ = closest_approach(run.trajectory, paper.P_RCM_NEW)
    assert d < 1e-3
    assert np.linalg.norm(run.trajectory[-1] - paper.default_goal()) > 0.05


def test_the_same_seed_gives_the_same_numbers(skill):
    a, b = (
        tasks.new_rcm(skill, x0=skill.start, goal=paper.default_goal(), n_updates=20, seed=4)
        for _ in range(2)
    )
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    np.testing.assert_array_equal(a.cost, b.cost)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"noise": -0.1}, "noise"),
        ({"n_rollouts": 1}, "n_rollouts"),
        ({"eta1": -1.0}, "eta1"),
        ({"eta3": -5.0}, "eta3"),
        ({"rcm_new": [2.0, 0.0, 0.5]}, "rcm.new"),
        ({"goal": [0.0, 3.0, 0.0]}, "goal"),
        ({"rcm_cost": "sometimes"}, "rcm_cost"),
    ],
)
def test_bad_settings_are_refused_by_name(skill, kwargs, name):
    args = {"x0": skill.start, "goal": paper.default_goal(), "n_updates": 2, **kwargs}
    with pytest.raises(ValueError, match=name):
        tasks.new_rcm(skill, **args)


def test_original_rcm_refuses_a_far_rcm_and_negative_disturbance(skill):
    with pytest.raises(ValueError, match="rcm.original"):
        tasks.original_rcm(skill, x0=skill.start, goal=paper.default_goal(), rcm=[0, 0, 5.0])
    with pytest.raises(ValueError, match="disturbance"):
        tasks.original_rcm(skill, x0=skill.start, goal=paper.default_goal(), disturbance=-1)
