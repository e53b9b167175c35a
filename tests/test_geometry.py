"""Distances to a path as a curve (Fig. 6's measure), against brute force."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill.core.geometry import polyline_distance
from rcmskill.experiments.pi2_original_rcm import reference_distance


def test_the_distance_to_a_polyline_is_that_to_its_densely_sampled_curve():
    rng = np.random.default_rng(0)
    line = np.cumsum(rng.normal(size=(50, 3)), axis=0)
    points = line[::3] + rng.normal(scale=0.3, size=(17, 3))
    s = np.linspace(0.0, 1.0, 4001)[:, None]
    dense = np.concatenate([line[j] + s * (line[j + 1] - line[j]) for j in range(len(line) - 1)])
    brute = np.linalg.norm(points[:, None] - dense[None], axis=-1).min(axis=1)
    np.testing.assert_allclose(polyline_distance(points, line), brute, atol=2e-4)
    np.testing.assert_allclose(polyline_distance(line, line), 0.0, atol=1e-12)
    # leading axes and chunks: the same numbers
    both = np.stack([points, points[::-1]])
    np.testing.assert_allclose(
        polyline_distance(both, line, chunk=5), np.stack([brute, brute[::-1]]), atol=2e-4
    )
    with pytest.raises(ValueError, match="polyline"):
        polyline_distance(points, line[:1])


def test_a_path_late_along_the_same_curve_is_far_per_step_and_on_it_in_space():
    """Why Fig. 6 is measured as a curve: the same path, 30 samples late, is millimetres
    away at the same time step and nowhere off the curve."""
    t = np.linspace(0.0, 1.0, 1000)
    curve = np.stack([0.01 * np.sin(3 * t), 0.01 * t, -0.2 * t], axis=1)
    late = curve[np.clip(np.arange(1000) - 30, 0, 999)]
    d = reference_distance(late, curve)
    assert d["reference_spatial_max_mm"] < 1e-9
    assert d["reference_rms_mm"] > 3.0  # 30 samples of a 0.2 m movement: ~6 mm at the end
    off = curve + np.array([0.002, 0.0, 0.0])  # 2 mm beside it: both see it
    d = reference_distance(off, curve)
    assert d["reference_spatial_rms_mm"] == pytest.approx(2.0, rel=0.05)
    assert d["reference_rms_mm"] == pytest.approx(2.0, rel=1e-9)
