"""Cost terms of sec. IV.B, each against a direct computation."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill.costs import (
    Acceleration,
    Cost,
    LineDistance,
    PathDistance,
    PointDistance,
    TerminalGoal,
    ViaPoint,
)
from rcmskill.dmp import Rollout
from rcmskill.geometry import closest_approach, distance_to_segment


@pytest.fixture
def rollout():
    rng = np.random.default_rng(0)
    X = np.cumsum(rng.normal(scale=1e-3, size=(4, 200, 3)), axis=1)
    V = np.gradient(X, axis=1)
    return Rollout(X, V, np.gradient(V, axis=1))


def test_line_distance_is_the_distance_to_the_start_goal_segment(rollout):
    a, b = np.zeros(3), np.array([0.0, 0.0, -0.1])
    r = LineDistance(2.0, a, b)(rollout)
    X = rollout.X
    for k, t in [(0, 0), (1, 50), (3, 199)]:
        p = X[k, t]
        u = np.clip(p @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        assert r[k, t] == pytest.approx(2.0 * np.linalg.norm(p - (a + u * (b - a))))
    # beyond the ends the distance is to the end point, not to the infinite line
    assert distance_to_segment(np.array([0.0, 0.0, 1.0]), a, b) == pytest.approx(1.0)


def test_acceleration_is_in_metres_per_second_squared(rollout):
    per_sample = Acceleration(1e3)(rollout)
    per_second = Acceleration(1e3, sample_time=1e-3)(rollout)
    np.testing.assert_allclose(per_sample, 1e3 * np.linalg.norm(rollout.A, axis=-1))
    np.testing.assert_allclose(per_second, 1e6 * per_sample)


def test_via_point_is_charged_once_at_the_closest_approach(rollout):
    point = rollout.X[2, 120] + [2e-4, 0, 0]
    r = ViaPoint(1e10, point, charge="closest")(rollout)
    d, i = closest_approach(rollout.X, point)
    assert np.all(np.count_nonzero(r, axis=1) <= 1)
    np.testing.assert_allclose(r.sum(axis=1), 1e10 * d)
    assert r[2, i[2]] == pytest.approx(1e10 * d[2])
    end = ViaPoint(1e10, point)(rollout)  # the default books it with the terminal cost
    assert np.all(end[:, :-1] == 0)
    np.testing.assert_allclose(end[:, -1], 1e10 * d)
    with pytest.raises(ValueError, match="charge"):
        ViaPoint(1.0, point, charge="sometimes")
    fixed = ViaPoint(1.0, point, step=30)(rollout)
    np.testing.assert_allclose(fixed[:, 30], np.linalg.norm(rollout.X[:, 30] - point, axis=1))


def test_literal_rcm_distance_and_terminal_and_reference(rollout):
    p = np.array([0.01, 0.0, 0.0])
    np.testing.assert_allclose(
        PointDistance(3.0, p)(rollout), 3.0 * np.linalg.norm(rollout.X - p, axis=-1)
    )
    term = TerminalGoal(5.0, p)(rollout)
    assert np.all(term[:, :-1] == 0)
    np.testing.assert_allclose(term[:, -1], 5.0 * np.linalg.norm(rollout.X[:, -1] - p, axis=1))
    ref = rollout.X[0]
    assert np.all(PathDistance(1.0, ref)(rollout)[0] == 0)


def test_cost_sums_terms_and_breaks_them_down(rollout):
    terms = (Acceleration(1.0), TerminalGoal(2.0, np.zeros(3)))
    c = Cost(terms)
    np.testing.assert_allclose(c(rollout), terms[0](rollout) + terms[1](rollout))
    bd = c.breakdown(rollout)
    np.testing.assert_allclose(bd["TerminalGoal"], terms[1](rollout).sum(axis=1))


def test_cost_adds_the_terms_in_place_exactly_as_their_sum(rollout):
    point = rollout.X[1, 80]
    terms = (
        LineDistance(1e6, rollout.X[0, 0], rollout.X[0, -1], through=point),
        Acceleration(1e3, sample_time=1e-3),
        TerminalGoal(1e9, np.zeros(3)),
        ViaPoint(1e10, point),
        ViaPoint(1e4, point, charge="closest"),
        ViaPoint(1.0, point, step=30),
        lambda r: np.ones(r.X.shape[:2]),  # any callable term
    )
    total = terms[0](rollout)
    for term in terms[1:]:
        total = total + term(rollout)
    np.testing.assert_array_equal(Cost(terms)(rollout), total)


@pytest.mark.parametrize("weight", [-1.0, np.nan])
def test_negative_or_nan_weights_are_refused(weight):
    with pytest.raises(ValueError, match="weight"):
        Acceleration(weight)
