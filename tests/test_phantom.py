"""The phantom abdomen: its upper wall holds both of the paper's ports, its checks and boxes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill.sim.phantom import TABLE_TOP, Phantom


@pytest.fixture(scope="module")
def phantom(cfg):
    return Phantom(cfg.rcm.original, cfg.phantom)


@pytest.fixture(scope="module", params=["original", "new"])
def port(request, cfg):
    return np.asarray(getattr(cfg.rcm, request.param))


def vertical_hits(boxes, xy):
    """The z-interval in which the vertical line above ``xy`` runs inside each box (slabs in
    the box frame), or None where it misses."""
    out = []
    d = boxes.rotation[2]  # the line's direction e_z, in the boxes' frame
    for c, h in zip(boxes.centres, boxes.half_extents, strict=True):
        q0 = (np.r_[xy, 0.0] - c) @ boxes.rotation  # the point at z = 0, in the box frame
        lo, hi = -np.inf, np.inf
        for i in range(3):
            if abs(d[i]) < 1e-15:
                if abs(q0[i]) > h[i]:
                    lo, hi = np.inf, -np.inf
                continue
            a, b = sorted(((-h[i] - q0[i]) / d[i], (h[i] - q0[i]) / d[i]))
            lo, hi = max(lo, a), min(hi, b)
        out.append((lo, hi) if lo <= hi else None)
    return out


def test_both_paper_ports_lie_on_the_upper_wall(cfg, phantom, port):
    np.testing.assert_array_equal(phantom.check_port(port, "rcm.x"), port)
    # within a tenth of a millimetre of the mid-plane: the default slope is the ports' own
    assert abs(phantom.local(port)[2]) < 1e-4
    assert phantom.wall_height(port[:2]) == pytest.approx(port[2], abs=1e-4)
    np.testing.assert_allclose(phantom.local(cfg.rcm.original), 0.0, atol=1e-15)
    np.testing.assert_array_equal(phantom.check_goal(cfg.goal), cfg.goal)


def test_the_wall_frame_is_a_rotation_with_its_normal_up(phantom):
    R = phantom.rotation
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0)
    # e_u and e_v lie in the plane: moving along them keeps to the wall's height
    for axis in (R[:, 0], R[:, 1]):
        p = phantom.origin + 0.05 * axis
        assert phantom.wall_height(p[:2]) == pytest.approx(p[2], abs=1e-15)
    assert R[2, 2] > 0.99


@pytest.mark.parametrize("offset", [0.02, -0.02, 0.006])
def test_a_port_off_the_wall_is_refused_with_the_height_it_needs(cfg, phantom, offset):
    new = np.asarray(cfg.rcm.new)
    off = new + [0.0, 0.0, offset]
    with pytest.raises(ValueError) as err:
        phantom.check_port(off, "rcm.new")
    msg = str(err.value)
    assert msg.startswith("rcm.new=")
    assert ("above" if offset > 0 else "below") in msg
    assert f"set its z to {phantom.wall_height(off[:2]):.4f}" in msg
    assert "phantom.wall_tolerance" in msg
    within = new + [0.0, 0.0, 0.8 * cfg.phantom.wall_tolerance * phantom.rotation[2, 2]]
    phantom.check_port(within, "rcm.new")


@pytest.mark.parametrize("axis", [0, 1])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_port_outside_the_footprint_is_refused_with_the_limit(cfg, phantom, axis, side):
    # the port's square must fit inside the side walls: |u| + port_width / 2 <= half_u - wall,
    # in the wall frame; the message gives the limit in x (or y) about rcm.original
    R = phantom.rotation
    half = np.asarray(cfg.phantom.half_extent)[axis]
    cos = R[axis, axis]
    limit = half - (cfg.phantom.wall + cfg.phantom.port_width / 2) * cos
    xy = np.asarray(cfg.rcm.original[:2], dtype=float)
    inside, outside = xy.copy(), xy.copy()
    inside[axis] += side * (limit - 1e-3)
    outside[axis] += side * (limit + 1e-3)
    phantom.check_port(phantom.on_wall(inside), "rcm.new")
    with pytest.raises(ValueError) as err:
        phantom.check_port(phantom.on_wall(outside), "rcm.new")
    msg = str(err.value)
    assert msg.startswith("rcm.new=") and "outside the phantom's upper wall" in msg
    assert f"{limit:.3f} m" in msg and "phantom.half_extent" in msg


@pytest.mark.parametrize(
    ("shift", "why"),
    [
        ([0.0, 0.0, 0.02], "above the wall"),
        ([0.0, 0.0, 0.0], "in the wall"),
        ([0.0, 0.0, -0.25], "under the table"),
        ([0.2, 0.0, -0.08], "beside the phantom"),
        ([0.0, -0.16, -0.08], "beside the phantom"),
    ],
)
def test_a_goal_outside_the_cavity_is_refused_with_the_heights_it_needs(cfg, phantom, shift, why):
    goal = np.asarray(cfg.rcm.original) + shift
    with pytest.raises(ValueError) as err:
        phantom.check_goal(goal, "goal")
    msg = str(err.value)
    floor = TABLE_TOP + cfg.phantom.wall
    top = phantom.wall_height(goal[:2]) - cfg.phantom.wall / 2 / phantom.rotation[2, 2]
    assert msg.startswith("goal=") and "not inside the phantom's cavity" in msg, why
    assert f"between {floor:.4f} and {top:.4f} m" in msg
    inside = np.r_[goal[:2], 0.5 * (floor + top)]
    if why in ("above the wall", "in the wall", "under the table"):
        phantom.check_goal(inside, "goal")  # the same x, y at a height in the range is taken


def test_bad_points_are_refused_by_name(phantom):
    with pytest.raises(ValueError, match=r"rcm.new must be a finite point"):
        phantom.check_port([0.0, np.nan, 0.2], "rcm.new")
    with pytest.raises(ValueError, match=r"goal must be a finite point"):
        phantom.check_goal([0.0, 0.2], "goal")


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"slope": [1.5, 0.0]}, "phantom.slope"),
        ({"half_extent": [0.01, 0.15]}, "phantom.half_extent"),
        ({"wall": 0.0}, "phantom.wall"),
        ({"port_width": 0.2}, "phantom.port_width"),
        ({"wall_tolerance": -0.001}, "phantom.wall_tolerance"),
    ],
)
def test_bad_settings_are_refused_by_key(cfg, changes, key):
    with pytest.raises(ValueError, match=f"^{key}="):
        Phantom(cfg.rcm.original, dataclasses.replace(cfg.phantom, **changes))


def test_an_rcm_near_the_table_is_refused(cfg):
    with pytest.raises(ValueError, match="rcm.original"):
        Phantom([-0.4, 0.4, 0.02], cfg.phantom)
    with pytest.raises(ValueError, match="rcm.original"):
        Phantom([-0.4, 0.4], cfg.phantom)


def test_the_port_is_open(phantom, port):
    """A vertical line through the port meets no box; one beside it meets the upper wall."""
    boxes = phantom.boxes(port)
    assert boxes.centres.shape == (8, 3) and boxes.half_extents.shape == (8, 3)
    assert all(h is None for h in vertical_hits(boxes, port[:2]))
    pw = phantom.port_width / 2
    for du in (-0.8 * pw, 0.8 * pw):  # still inside the hole, either side of its centre
        xy = (port + du * phantom.rotation[:, 0] + du * phantom.rotation[:, 1])[:2]
        assert all(h is None for h in vertical_hits(boxes, xy))


def test_the_wall_is_hit_elsewhere_at_the_planes_height(cfg, phantom, port):
    """Every vertical line through the footprint, inside the side walls and off the port,
    crosses the upper wall's whole thickness about its mid-plane, and nothing else."""
    boxes = phantom.boxes(port)
    thickness = phantom.wall / phantom.rotation[2, 2]
    inner = np.asarray(cfg.phantom.half_extent) - 2 * cfg.phantom.wall
    hole = phantom.port_width / 2 + phantom.wall  # clear of the hole, with a margin
    checked = 0
    for gx in np.linspace(-1.0, 1.0, 9):
        for gy in np.linspace(-1.0, 1.0, 9):
            xy = np.asarray(cfg.rcm.original[:2]) + inner * [gx, gy]
            if np.all(np.abs(xy - port[:2]) < hole):
                continue
            hits = vertical_hits(boxes, xy)
            top = [h for h in hits[4:] if h is not None]  # the upper wall's pieces
            z = phantom.wall_height(xy)
            assert top, xy
            assert min(h[0] for h in top) == pytest.approx(z - thickness / 2, abs=1e-12)
            assert max(h[1] for h in top) == pytest.approx(z + thickness / 2, abs=1e-12)
            # near a side wall the line may meet it too (it stands perpendicular to the tilted
            # upper wall), but only inside the cavity, below the upper wall
            assert all(h[1] < z - thickness / 2 for h in hits[:4] if h is not None), xy
            checked += 1
    assert checked >= 75


def test_the_side_walls_reach_the_table_and_enclose_the_footprint(cfg, phantom, port):
    boxes = phantom.boxes(port)
    corners = boxes.corners()
    assert corners.shape == (8, 8, 3)
    for i in range(4):  # the side walls stand perpendicular to the upper wall
        w = phantom.local(corners[i])[:, 2]
        bottom = corners[i][w < 0]
        assert len(bottom) == 4 and np.all(bottom[:, 2] <= TABLE_TOP)  # into the table
        assert w.max() == pytest.approx(cfg.phantom.wall / 2, abs=1e-12)  # up to the top face
    # in the wall frame the outer faces are at the footprint's edges, taken on the mid-plane
    half = np.asarray(cfg.phantom.half_extent)
    R = phantom.rotation
    local = phantom.local(corners[:4].reshape(-1, 3))
    np.testing.assert_allclose(local[:, 0].min() * R[0, 0], -half[0], atol=1e-12)
    np.testing.assert_allclose(local[:, 0].max() * R[0, 0], half[0], atol=1e-12)
    np.testing.assert_allclose(local[:, 1].min() * R[1, 1], -half[1], atol=1e-12)
    np.testing.assert_allclose(local[:, 1].max() * R[1, 1], half[1], atol=1e-12)
    # the upper wall's pieces and the side walls share the top face
    for i in range(4, 8):
        w = phantom.local(corners[i])[:, 2]
        np.testing.assert_allclose(np.sort(w), np.repeat([-0.5, 0.5], 4) * phantom.wall, atol=1e-12)


def test_the_boxes_quaternion_is_their_rotation(phantom, port):
    boxes = phantom.boxes(port)
    x, y, z, w = boxes.quaternion()
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    # 1e-7: the library's quaternion takes square roots of differences that are zero for this
    # rotation about one axis (rounding noise of 1e-16 becomes 1e-8); a convention error is O(1)
    np.testing.assert_allclose(R, boxes.rotation, atol=1e-7)
    assert np.linalg.norm([x, y, z, w]) == pytest.approx(1.0, abs=1e-12)
