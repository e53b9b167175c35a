"""Cost terms of sec. IV.B, each against a direct computation."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill.core.dmp import Rollout
from rcmskill.core.geometry import closest_approach, distance_to_segment
from rcmskill.learning.costs import (
    Acceleration,
    Cost,
    LineDistance,
    PathDistance,
    PointDistance,
    TerminalGoal,
    ViaPoint,
)


@pytest.fixture
def rollout():
    rng = np.random.default_rng(0)
    X = np.cumsum(rng.normal(scale=1e-3, size=(4, 200, 3)), axis=1)
    V = np.gradient(X, axis=1)
    return Rollout(X, V, np.gradient(V, axis=1))


def _segment(P, a, b):
    """Distance of the points P (..., 3) to the segment a-b, written out."""
    u = np.clip((P - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    return np.linalg.norm(P - (a + u[..., None] * (b - a)), axis=-1)


def test_line_distance_is_the_distance_to_the_start_goal_segment(rollout):
    a, b = np.zeros(3), np.array([0.0, 0.0, -0.1])
    r = LineDistance(2.0, a, b)(rollout)
    np.testing.assert_allclose(r, 2.0 * _segment(rollout.X, a, b), rtol=1e-12, atol=1e-15)
    # beyond the ends the distance is to the end point, not to the infinite line
    assert distance_to_segment(np.array([0.0, 0.0, 1.0]), a, b) == pytest.approx(1.0)
    assert distance_to_segment(np.array([0.3, 0.0, -0.5]), a, b) == pytest.approx(0.5)


def test_a_line_through_a_point_is_the_nearer_of_its_two_segments(rollout):
    a, via, b = np.zeros(3), np.array([0.01, 0.0, -0.02]), np.array([0.0, 0.0, -0.1])
    r = LineDistance(3.0, a, b, through=via)(rollout)
    expected = 3.0 * np.minimum(_segment(rollout.X, a, via), _segment(rollout.X, via, b))
    np.testing.assert_allclose(r, expected, rtol=1e-12, atol=1e-15)
    assert not np.allclose(r, LineDistance(3.0, a, b)(rollout))


def test_acceleration_is_in_metres_per_second_squared(rollout):
    per_sample = Acceleration(1e3, sample_time=1.0)(rollout)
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
    path = PathDistance(2.0, ref)(rollout)
    assert np.all(path[0] == 0)  # the reference itself, at every step
    np.testing.assert_allclose(path, 2.0 * np.linalg.norm(rollout.X - ref, axis=-1))
    assert np.all(path[1:, 1:] > 0)
    with pytest.raises(ValueError, match="reference"):
        PathDistance(1.0, ref[:-1])(rollout)


def test_cost_sums_terms_and_breaks_them_down(rollout):
    terms = (Acceleration(1.0, sample_time=1.0), TerminalGoal(2.0, np.zeros(3)))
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


@pytest.mark.parametrize("weight", [-1.0, np.nan, np.inf])
@pytest.mark.parametrize(
    ("term", "args"),
    [
        (Acceleration, {"sample_time": 1.0}),
        (PointDistance, {"point": [0.0, 0.0]}),
        (ViaPoint, {"point": [0.0, 0.0]}),
        (TerminalGoal, {"goal": [0.0, 0.0]}),
        (LineDistance, {"start": [0.0, 0.0], "end": [1.0, 0.0]}),
    ],
)
def test_negative_or_nan_weights_are_refused(term, args, weight):
    term(1.0, **args)  # a good weight is taken
    with pytest.raises(ValueError, match=f"{term.__name__}: weight"):
        term(weight, **args)


def test_bad_points_and_sample_times_are_refused():
    with pytest.raises(ValueError, match="LineDistance.end"):
        LineDistance(1.0, np.zeros(3), [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="ViaPoint.point"):
        ViaPoint(1.0, np.zeros((2, 3)))
    for sample_time in (0.0, None):
        with pytest.raises(ValueError, match="sample_time"):
            Acceleration(1.0, sample_time=sample_time)
    with pytest.raises(ValueError, match="sample_time"):
        Acceleration(1.0)  # no default: seconds per sample live in the config


def test_a_fixed_via_step_outside_the_movement_is_refused(rollout):
    with pytest.raises(ValueError, match="ViaPoint.step=200"):
        ViaPoint(1.0, np.zeros(3), step=200)(rollout)
