"""Tests of rcmskill.robot: the arms, the scene, the RCM inverse kinematics, the run, the images."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from functools import cache
from math import factorial
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from rcmskill.core.paper import GOAL as _GOAL
from rcmskill.core.paper import P_RCM as _P_RCM
from rcmskill.core.paper import P_RCM_NEW as _P_RCM_NEW
from rcmskill.demos import SyntheticDemos
from rcmskill.sim import robot
from rcmskill.sim.phantom import Phantom, PhantomSettings
from rcmskill.sim.robot import RobotSettings
from rcmskill.sim.robot.model import pybullet as p  # imported quietly


def min_jerk_via(start, via, goal, n=1000):
    """Minimum-jerk path from rest to rest through a via point (Flash and Hogan 1985).

    Two quintics meeting at the via point with continuous derivatives up to the fourth; the
    passage time is the one of least jerk. Returns ndarray, shape (n, 3).
    """
    start, via, goal = (np.asarray(x, dtype=float) for x in (start, via, goal))

    def row(t, d):
        return [factorial(k) / factorial(k - d) * t ** (k - d) if k >= d else 0.0 for k in range(6)]

    def coefficients(t1):
        A, B = np.zeros((12, 12)), np.zeros((12, 3))
        for d in range(3):
            A[2 * d, :6], A[2 * d + 1, 6:] = row(0.0, d), row(1.0, d)
            if d == 0:
                B[0], B[1] = start, goal
        A[6, :6], A[7, 6:], B[6], B[7] = row(t1, 0), row(t1, 0), via, via
        for d in range(1, 5):
            A[7 + d, :6], A[7 + d, 6:] = row(t1, d), -np.array(row(t1, d))
        return np.linalg.solve(A, B)

    def jerk(t1):  # integral of the squared third derivative, both pieces
        C = coefficients(t1)
        t = np.linspace(0.0, 1.0, 2001)
        J = np.array([row(x, 3) for x in t])
        return np.sum(np.where((t <= t1)[:, None], J @ C[:6], J @ C[6:]) ** 2)

    t1 = minimize_scalar(jerk, bounds=(0.2, 0.8), method="bounded").x
    C = coefficients(t1)
    t = np.linspace(0.0, 1.0, n)
    T = np.vander(t, 6, increasing=True)
    return np.where((t <= t1)[:, None], T @ C[:6], T @ C[6:])


P_RCM, P_RCM_NEW, GOAL = np.array(_P_RCM), np.array(_P_RCM_NEW), np.array(_GOAL)
START = P_RCM + SyntheticDemos().start_above_rcm  # the centre of the demonstrations' starts
PHANTOM = Phantom(P_RCM)
SETTINGS = RobotSettings()
PATHS = {
    "a": (min_jerk_via(START, P_RCM, GOAL), P_RCM),  # straight puncture
    "b": (min_jerk_via(START, P_RCM_NEW, GOAL), P_RCM_NEW),  # oblique, new RCM
}
#: The LWR4+'s link lengths, m: base to shoulder (A2), to elbow (A4), to wrist (A6), to flange
#: (KUKA "Lightweight Robot 4+ Specification", 2010; the DH d_i of robot/data/lwr4plus.urdf).
LWR_LINKS = (0.3105, 0.4, 0.39, 0.078)


def settings(**changes) -> RobotSettings:
    return dataclasses.replace(SETTINGS, **changes)


@cache
def run_of(name: str, case: str) -> robot.RobotRun:
    """The default settings' run of an arm on a path (each made once per session)."""
    X, port = PATHS[case]
    return robot.run(X, port, phantom=PHANTOM, settings=settings(name=name))


@pytest.fixture(scope="module")
def run_b():
    return run_of("lwr4plus", "b")


def _link(model, name):
    for j in range(p.getNumJoints(model.body, physicsClientId=model.client)):
        if p.getJointInfo(model.body, j, physicsClientId=model.client)[12].decode() == name:
            return np.array(
                p.getLinkState(
                    model.body, j, computeForwardKinematics=1, physicsClientId=model.client
                )[4]
            )
    raise KeyError(name)


def _ray(client, a, b):
    return p.rayTest(np.asarray(a).tolist(), np.asarray(b).tolist(), physicsClientId=client)[0]


# -- the arms ------------------------------------------------------------------------------------


def test_lwr4plus_urdf_lengths_axes_and_limits():
    with robot.bullet() as c:
        m = robot.load_robot(c, "lwr4plus", tool_length=0.2, tool_diameter=0.006)
        info = [p.getJointInfo(m.body, j, physicsClientId=c) for j in m.joints]
        assert len(m.joints) == 7 and all(i[2] == p.JOINT_REVOLUTE for i in info)
        limits = np.degrees(m.q_limits)
        np.testing.assert_allclose(limits[:, 1], [170, 120, 170, 120, 170, 120, 170], atol=1e-6)
        np.testing.assert_allclose(limits[:, 0], -limits[:, 1])
        m.set_q(np.zeros(7))
        # straight up: shoulder (A2), elbow (A4), wrist (A6), flange, tip
        heights = np.cumsum(LWR_LINKS)  # 0.3105, 0.7105, 1.1005, 1.1785 m
        names = ("lwr_link_2", "lwr_link_4", "lwr_link_6", "lwr_flange")
        for name, z in zip(names, heights, strict=True):
            np.testing.assert_allclose(_link(m, name), [0.0, 0.0, z], atol=1e-6)
        tip, axis = m.tip_pose()
        np.testing.assert_allclose(tip, [0.0, 0.0, 1.1785 + 0.2], atol=1e-6)
        np.testing.assert_allclose(axis, [0.0, 0.0, 1.0], atol=1e-6)
        axes = np.array([i[13] for i in info])  # all frames are aligned at the zero pose
        np.testing.assert_allclose(
            axes, [[0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1]]
        )


def test_iiwa_loads_with_the_same_tool():
    with robot.bullet() as c:
        m = robot.load_robot(c, "iiwa", tool_length=0.25, tool_diameter=0.006)
        assert len(m.joints) == 7
        tip, axis = m.tip_pose(np.zeros(7))
        # LBR iiwa 14 R820: 0.36 + 0.42 + 0.4 + 0.126 m to the flange
        np.testing.assert_allclose(tip, [0.0, 0.0, 1.306 + 0.25], atol=1e-6)
        np.testing.assert_allclose(axis, [0.0, 0.0, 1.0], atol=1e-6)
        with pytest.raises(ValueError, match="robot must be one of"):
            robot.load_robot(c, "ur5", tool_length=0.25, tool_diameter=0.006)
        with pytest.raises(ValueError, match="tool_length must be in"):
            robot.load_robot(c, "iiwa", tool_length=0.0, tool_diameter=0.006)


@pytest.mark.parametrize(("name", "expected"), [("lwr4plus", 1.1785), ("iiwa", 1.306)])
def test_reach_is_the_stretched_flange_distance(name, expected):
    assert robot.reach(name) == pytest.approx(expected, abs=1e-12)
    # and it is where PyBullet puts the flange with the arm straight up
    with robot.bullet() as c:
        m = robot.load_robot(c, name, tool_length=0.1, tool_diameter=0.006)
        tip, axis = m.tip_pose(np.zeros(7))
        assert np.linalg.norm(tip - 0.1 * axis) == pytest.approx(expected, abs=1e-6)
    with pytest.raises(ValueError, match="robot must be one of"):
        robot.reach("ur5")


def test_urdf_with_tool_appends_the_tip_and_resolves_meshes_on_request():
    text = robot.urdf_with_tool("lwr4plus", tool_length=0.2, tool_diameter=0.008)
    source = robot.ROBOTS["lwr4plus"]["urdf"].read_text()
    assert text.startswith(source.rpartition("</robot>")[0])  # the arm itself is unchanged
    root = ET.fromstring(text)
    assert {"tool_shaft", "tool_tip"} <= {link.get("name") for link in root.iter("link")}
    joints = {j.get("name"): j for j in root.iter("joint")}
    assert joints["tool_mount"].find("parent").get("link") == "lwr_flange"
    assert joints["tool_tip_joint"].find("origin").get("xyz") == "0 0 0.2"
    assert root.find("link[@name='tool_shaft']/visual/geometry/cylinder").get("radius") == "0.004"

    def meshes(urdf):
        return [m.get("filename") for m in ET.fromstring(urdf).iter("mesh")]

    kw = dict(tool_length=0.25, tool_diameter=0.006)
    relative = meshes(robot.urdf_with_tool("iiwa", **kw))  # as written: for an export
    assert relative and all(f.startswith("meshes/") for f in relative)
    folder = robot.ROBOTS["iiwa"]["urdf"].parent
    absolute = meshes(robot.urdf_with_tool("iiwa", mesh_dir=folder, **kw))  # for loading
    assert all(Path(f).is_absolute() and Path(f).is_file() for f in absolute)
    assert [Path(f).relative_to(folder).as_posix() for f in absolute] == relative


@pytest.mark.slow
@pytest.mark.parametrize(("verbose", "banner"), [(None, False), ("0", False), ("1", True)])
def test_importing_the_package_prints_pybullets_banner_only_when_verbose(verbose, banner):
    env = {k: v for k, v in os.environ.items() if k != "RCMSKILL_VERBOSE"}
    if verbose is not None:
        env["RCMSKILL_VERBOSE"] = verbose
    out = subprocess.run(
        [sys.executable, "-c", "import rcmskill.sim.robot"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    assert ("pybullet build time" in out.stdout + out.stderr) is banner


# -- inverse kinematics and the tool axis ------------------------------------------------------


@pytest.mark.parametrize("name", ["lwr4plus", "iiwa"])
def test_ik_reaches_random_targets_through_random_rcms(name):
    rng = np.random.default_rng(7)
    with robot.bullet() as c:
        m = robot.load_robot(c, name, tool_length=0.25, tool_diameter=0.006)
        lo, hi = m.q_limits.T
        for _ in range(10):
            q_true = rng.uniform(0.7 * lo, 0.7 * hi)
            target, axis = m.tip_pose(q_true)
            rcm = target - axis * rng.uniform(0.03, 0.15)  # on the shaft, above the tip
            seed = np.clip(q_true + rng.normal(0.0, 0.2, 7), lo, hi)
            assert np.linalg.norm(m.tip_pose(seed)[0] - target) > 5e-3  # a real search
            want = (target - rcm) / np.linalg.norm(target - rcm)
            q = robot.solve_ik(m, target[None], want[None], seed)[0]
            tip, u = m.tip_pose(q)
            # converged to the solver's tol (1e-6 m and rad; it achieves about 3e-7 here), far
            # inside its fail_tol of 1e-4
            assert np.linalg.norm(tip - target) < 1e-6
            assert np.linalg.norm(u - want) < 1e-6
            along = (tip - rcm) @ u
            assert 0.0 < along < 0.25  # the RCM lies on the shaft ...
            assert np.linalg.norm(tip - rcm - along * u) < 1e-6  # ... within a micrometre
            assert np.all(q >= lo) and np.all(q <= hi)


def test_unreachable_target_names_sample_and_distance():
    with robot.bullet() as c:
        m = robot.load_robot(c, "lwr4plus", tool_length=0.25, tool_diameter=0.006)
        q0 = np.radians([135, -36, 0, 40, 0, -103, 0])
        tips = np.array([m.tip_pose(q0 + 0.01 * k)[0] for k in range(6)])
        axes = np.tile([0.0, 0.0, -1.0], (6, 1))
        tips[4] = [3.0, 0.0, 1.0]
        with pytest.raises(ValueError, match=r"sample 4\b") as err:
            robot.solve_ik(m, tips, axes, q0)
        mm = float(re.search(r"tip ([\d.]+) mm", str(err.value)).group(1))
        # the tool tip reaches at most 1.43 m from the shoulder at 0.31 m height
        assert 1000.0 < mm < 3000.0


def test_rcm_axes_aim_then_pass_through_the_rcm():
    X, rcm = PATHS["b"]
    axes, inserted = robot.rcm_axes(X, rcm, aim=0.03)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0)
    k = np.flatnonzero(inserted)
    assert k.size and k[0] > 0 and np.all(np.diff(k) == 1)  # out, then in, once
    assert np.all(X[inserted, 2] < rcm[2] + 1e-4)  # in means below the upper wall
    d = np.linalg.norm(X - rcm, axis=1)
    near = 2e-3  # the passage zone's smallest radius (rcm_axes' near), where the axis turns
    inside = inserted & (d > near)
    np.testing.assert_allclose(axes[inside], (X[inside] - rcm) / d[inside, None], atol=1e-9)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))]
    aiming = ~inserted & (s > s[k[0]] - 0.03) & (d > near)
    assert aiming.sum() > 10
    np.testing.assert_allclose(axes[aiming], (rcm - X[aiming]) / d[aiming, None], atol=1e-6)
    turn = np.degrees(np.arccos(np.clip(np.sum(axes[1:] * axes[:-1], axis=1), -1.0, 1.0)))
    assert turn.max() < 0.5  # nothing turns abruptly (deg per sample)


# -- the scene -----------------------------------------------------------------------------------


def test_the_phantom_in_pybullet_is_that_of_its_boxes():
    port, ph = P_RCM_NEW, PHANTOM
    boxes, nz = ph.boxes(port), ph.rotation[2, 2]
    down = np.array([0.0, 0.0, 0.1])
    with robot.bullet() as c:
        scene = robot.build_scene(c, ph, port, cutaway=False)
        assert _ray(c, port + down, port - down / 2)[0] == -1  # the port is open
        for offset in ([0.02, 0, 0], [0, -0.02, 0], [-0.08, 0, 0], [-0.2, 0.1, 0]):
            a = port + offset
            hit = _ray(c, a + down, a - down)
            assert hit[0] == scene["phantom"]
            # the tilted wall's top surface there (1 cm thick across, 1 / nz vertically)
            top = ph.wall_height(a[:2]) + ph.wall / 2.0 / nz
            assert abs(hit[3][2] - top) < 1e-4
        # the goal lies under the wall, in the cavity
        up = _ray(c, GOAL, GOAL + [0.0, 0.0, 1.0])
        assert up[0] == scene["phantom"]
        assert abs(up[3][2] - (ph.wall_height(GOAL[:2]) - ph.wall / 2.0 / nz)) < 1e-4
        # the side wall at +u (box 1) stands where its box is: the ray meets its inner face
        e_u, (c1, h1) = boxes.rotation[:, 0], (boxes.centres[1], boxes.half_extents[1])
        s = (-h1[0] - (GOAL - c1) @ e_u) / e_u[0]
        hit = _ray(c, GOAL, GOAL + [1.0, 0.0, 0.0])
        assert hit[0] == scene["phantom"]
        np.testing.assert_allclose(hit[3], GOAL + [s, 0.0, 0.0], atol=1e-4)
        with pytest.raises(ValueError, match="above the phantom's upper wall"):
            robot.build_scene(c, ph, port + [0.0, 0.0, 0.02], cutaway=False)
    # the cutaway leaves out the +v wall's visual only: it still stops the ray towards +y
    with robot.bullet() as c:
        scene = robot.build_scene(c, ph, port, cutaway=True)
        hit = _ray(c, GOAL, GOAL + [0.0, 1.0, 0.0])
        assert hit[0] == scene["phantom"]
        inner = boxes.centres[3] - boxes.half_extents[3, 1] * boxes.rotation[:, 1]
        assert hit[3][1] == pytest.approx(inner[1], abs=1e-4)


# -- the run -------------------------------------------------------------------------------------


def test_run_path_b_meets_the_acceptance_numbers(run_b):
    n = len(PATHS["b"][0])
    assert run_b.tip_executed.shape == run_b.tool_axis.shape == (n, 3)
    assert run_b.q.shape == (n, 7) and run_b.q_limits.shape == (7, 2)
    np.testing.assert_allclose(np.linalg.norm(run_b.tool_axis, axis=1), 1.0, atol=1e-6)
    assert run_b.inserted.any() and not run_b.inserted.all()
    m = run_b.metrics()
    json.dumps(m)
    assert m["tip_rms_mm"] <= 1.0 and m["tip_max_mm"] <= 2.0
    assert m["shaft_rcm_max_mm"] <= 1.0
    assert m["joint_margin_deg"] > 0.0
    assert np.all(run_b.q > run_b.q_limits[:, 0]) and np.all(run_b.q < run_b.q_limits[:, 1])
    assert m["contacts"] == 0
    # PyBullet caps the motor torques at their limits: the test is that they stay well below
    ratio = np.abs(run_b.torques) / run_b.torque_limits
    assert m["torque_ratio"] == pytest.approx(ratio.max()) and 0.0 < m["torque_ratio"] < 0.8
    # the tool really pivots: it turns by tens of degrees while it stays in the port
    a = run_b.tool_axis[run_b.inserted]
    assert np.degrees(np.arccos(a[0] @ a[-1])) > 20.0


def test_metrics_are_the_same_for_the_same_input_and_timings_are_apart(run_b):
    X, port = PATHS["b"]
    again = robot.run(X, port, phantom=PHANTOM, settings=SETTINGS)
    assert again.metrics() == run_b.metrics()
    np.testing.assert_array_equal(again.q, run_b.q)
    timings = run_b.timings()
    assert set(timings) == {"realtime_factor", "ik_ms_per_sample", "wall_time_s", "ik_time_s"}
    assert set(timings).isdisjoint(run_b.metrics())


def test_a_plan_is_the_runs_joint_path_and_its_verdict_before_the_physics(run_b):
    X, port = PATHS["b"]
    plan = robot.plan(X, port, phantom=PHANTOM, settings=SETTINGS)
    np.testing.assert_array_equal(plan.q, run_b.q_planned)
    m = plan.metrics()
    assert m["contacts"] == 0 and m["at_limit"] == 0
    assert m["joint_margin_deg"] > 0
    # executed from the plan: the very run (no inverse kinematics again)
    again = robot.run(X, port, phantom=PHANTOM, settings=SETTINGS, plan=plan)
    np.testing.assert_array_equal(again.q, run_b.q)
    assert again.ik_time == plan.ik_time
    with pytest.raises(ValueError, match="plan was made for another path, port, phantom or"):
        robot.run(X, port, phantom=PHANTOM, settings=settings(substeps=10), plan=plan)
    moved = X.copy()
    held = robot.plan(moved, port, phantom=PHANTOM, settings=SETTINGS)
    moved[-1] += 0.001  # the caller's array changed after the plan: not the plan's path
    with pytest.raises(ValueError, match="plan was made for another path"):
        robot.run(moved, port, phantom=PHANTOM, settings=SETTINGS, plan=held)
    other = Phantom(P_RCM, PhantomSettings(port_width=0.02))
    with pytest.raises(ValueError, match="plan was made for another path, port, phantom"):
        robot.run(X, port, phantom=other, settings=SETTINGS, plan=plan)
    # a tool too short: the wrist enters the port, in the plan as in the run
    short = settings(tool_length=0.06)
    planned = robot.plan(X, port, phantom=PHANTOM, settings=short).metrics()["contacts"]
    executed = robot.run(X, port, phantom=PHANTOM, settings=short).metrics()["contacts"]
    assert planned > 0 and executed > 0


@pytest.mark.parametrize(("name", "case"), [("lwr4plus", "a"), ("iiwa", "b")])
def test_run_tracks_and_keeps_the_shaft_in_the_port(name, case):
    m = run_of(name, case).metrics()
    assert m["tip_rms_mm"] <= 1.0
    assert m["shaft_rcm_max_mm"] <= 1.0
    assert m["joint_margin_deg"] > 0.0
    assert m["contacts"] == 0


def test_run_tells_shaft_contacts_from_arm_contacts():
    X, rcm = PATHS["b"]
    narrow_port = Phantom(P_RCM, PhantomSettings(port_width=0.007))
    narrow = robot.run(
        X, rcm, phantom=narrow_port, settings=SETTINGS
    ).metrics()  # the oblique shaft rubs the rim
    assert narrow["shaft_contacts"] > 0 and narrow["contacts"] == 0
    short = robot.run(X, rcm, phantom=PHANTOM, settings=settings(tool_length=0.06)).metrics()
    assert short["contacts"] > 0  # the wrist has to enter the port


def test_run_validates_its_inputs():
    X, rcm = PATHS["a"]
    with pytest.raises(ValueError, match="path must have shape"):
        robot.run(X[:, :2], rcm, phantom=PHANTOM, settings=SETTINGS)
    with pytest.raises(ValueError, match="port must have shape"):
        robot.run(X, rcm[:2], phantom=PHANTOM, settings=SETTINGS)
    with pytest.raises(ValueError, match=r"misses the RCM by 20\.00 mm"):
        robot.run(X, rcm + [0.02, 0.0, 0.0], phantom=PHANTOM, settings=SETTINGS)
    with pytest.raises(ValueError, match="robot.rate=0.0 is invalid"):
        robot.run(X, rcm, phantom=PHANTOM, settings=settings(rate=0.0))
    with pytest.raises(ValueError, match=r"port=.* above the phantom's upper wall"):
        robot.run(X, rcm + [0.0, 0.0, 0.02], phantom=PHANTOM, settings=SETTINGS)
    outside = np.concatenate([X, rcm[None] + [0.0, 0.0, 0.05]])
    with pytest.raises(ValueError, match=r"path\[-1\]=.* not inside the phantom's cavity"):
        robot.run(outside, rcm, phantom=PHANTOM, settings=SETTINGS)


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("name", "ur5", "robot.name='ur5' is invalid: it must be one of ['lwr4plus', 'iiwa']"),
        ("tool_length", 0.0, "robot.tool_length=0.0 is invalid: it must be in (0.0, 1.0]"),
        (
            "tool_diameter",
            0.035,
            "robot.tool_diameter 0.035 must be smaller than phantom.port_width 0.03",
        ),
        ("rate", 0, "robot.rate=0 is invalid: it must be in (0.0, 10000.0]"),
        ("substeps", 1.5, "robot.substeps=1.5 is invalid: it must be an integer in [1, 1000]"),
        ("solver_iterations", 0, "robot.solver_iterations=0 is invalid: it must be an integer"),
        ("port_tolerance", -0.001, "robot.port_tolerance=-0.001 is invalid: it must be finite"),
        ("position_gain", 0.0, "robot.position_gain=0.0 is invalid: it must be finite and > 0"),
        ("velocity_gain", -1.0, "robot.velocity_gain=-1.0 is invalid: it must be finite and >= 0"),
        ("frames", 1, "robot.frames=1 is invalid: it must be an integer in [2, 10000]"),
        ("frames", 1001, "robot.frames must be in [2, 1000]"),
        ("fps", 0.0, "robot.fps=0.0 is invalid: it must be in (0.0, 100.0]"),
        ("image", [480], "robot.image=[480] is invalid: it must be [width, height], each an"),
        ("image", [480, 4], "robot.image=[480, 4] is invalid"),
    ],
)
def test_check_options_names_the_bad_setting(field, value, match):
    robot.check_options(SETTINGS, PHANTOM, n_samples=1000)
    with pytest.raises(ValueError, match=re.escape(match)):
        robot.check_options(settings(**{field: value}), PHANTOM, n_samples=1000)


def test_check_options_bounds_the_frames_only_by_a_given_path_length():
    robot.check_options(settings(frames=5000), PHANTOM)  # run makes no frames
    with pytest.raises(ValueError, match=r"robot\.frames must be in \[2, 50\] .*, got 60$"):
        robot.check_options(SETTINGS, PHANTOM, n_samples=50)


# -- the renders ---------------------------------------------------------------------------------


def _arm_pixels(image):
    """The arm's and the tool's pixels: orange, or grey to blue (B >= R, not the white sky).

    Neither the table (brown), the phantom (pink) nor the goal (green) passes: their red
    exceeds their blue, or (the goal) their green both.
    """
    r, g, b = (image[..., i].astype(int) for i in range(3))
    orange = (r > 150) & (r > 2 * g) & (g > 40) & (b < 80)
    cool = (b >= r) & (image.min(axis=-1) < 235) & ~((g > r + 40) & (g > b + 40))
    return orange | cool


def test_render_returns_images_of_the_scene(run_b):
    a, b = robot.render(run_b, [0, len(run_b.q) - 1], width=160, height=120)
    assert a.shape == b.shape == (120, 160, 3) and a.dtype == np.uint8
    assert len(np.unique(a.reshape(-1, 3), axis=0)) > 20 and a.std() > 10
    orange = (a[..., 0] > 180) & (a[..., 1] > 50) & (a[..., 1] < 150) & (a[..., 2] < 80)
    assert orange.sum() > 100  # the arm is in view
    assert np.abs(a.astype(int) - b).mean() > 1.0  # and it moved
    (closed,) = robot.render(run_b, [-1], width=160, height=120, cutaway=False)
    changed = np.abs(closed.astype(int) - b).sum(axis=-1) > 30
    assert changed.sum() > 100  # the cutaway shows the cavity
    with pytest.raises(ValueError, match="samples must index"):
        robot.render(run_b, [1000], width=160, height=120)
    with pytest.raises(ValueError, match="at least 8 pixels"):
        robot.render(run_b, [0], width=4, height=120)


@pytest.mark.parametrize("name", ["lwr4plus", "iiwa"])
def test_render_frames_the_whole_arm_over_the_whole_run(name):
    run = run_of(name, "b")
    width, height = 160, 120
    samples = np.linspace(0, len(run.q) - 1, 16).round().astype(int)
    images = robot.render(run, samples, width=width, height=height)
    arm = np.any([_arm_pixels(im) for im in images], axis=0)  # where the arm ever was
    rows, cols = np.nonzero(arm)
    # in frame: nothing of the arm within 2 pixels of the border, at any sample ...
    assert rows.min() >= 2 and rows.max() < height - 2
    assert cols.min() >= 2 and cols.max() < width - 2
    # ... and large: it spans most of the image's height
    assert rows.max() - rows.min() > 0.6 * height


# -- key samples and the learned path -----------------------------------------------------------


def test_key_samples_cover_approach_passage_and_insertion():
    inserted = np.zeros(1000, dtype=bool)
    inserted[401:] = True  # the passage is sample 400
    k = robot.key_samples(inserted)
    np.testing.assert_array_equal(k, [0, 200, 400, 600, 799, 999])  # 400 + 599 * (1, 2) / 3
    assert robot.key_samples(inserted, n=4).tolist() == [0, 400, 700, 999]
    with pytest.raises(ValueError, match="n must be in"):
        robot.key_samples(inserted[:3], n=6)
    # a path inserted from its first sample: no room before the passage
    with pytest.raises(ValueError, match="no room for 3 distinct samples before"):
        robot.key_samples(np.ones(10, dtype=bool))
    assert robot.key_samples(np.r_[np.zeros(8, bool), np.ones(12, bool)]).min() >= 0


@pytest.fixture(scope="module")
def learned_run():
    """The paper profile's learned new-RCM path as notebook 06 saved it (seed 0), executed."""
    saved = np.load(Path(__file__).resolve().parents[1] / "results" / "data" / "robot_run.npz")
    return saved, robot.run(saved["tip_planned"], P_RCM_NEW, phantom=PHANTOM, settings=SETTINGS)


def test_the_learned_path_is_executed_within_the_acceptance_numbers(learned_run):
    saved, run = learned_run
    np.testing.assert_allclose(saved["rcm"], P_RCM_NEW)  # the path learned for the new port
    np.testing.assert_array_equal(run.tip_planned, saved["tip_planned"])
    m = run.metrics()
    assert m["tip_rms_mm"] <= 1.0
    assert m["shaft_rcm_max_mm"] <= 1.0
    assert np.all(run.q > run.q_limits[:, 0]) and np.all(run.q < run.q_limits[:, 1])
    assert m["contacts"] == 0
    # PyBullet caps the motor torques at the limits; the test is that they never get near them
    assert m["torque_ratio"] < 0.8
    # the shaft enters the port: inserted samples lie below the tilted wall's top
    tips = run.tip_executed[run.inserted]
    top = PHANTOM.wall_height(tips[:, :2]) + PHANTOM.wall / 2.0 / PHANTOM.rotation[2, 2]
    assert np.all(tips[:, 2] < top)


def test_a_path_the_robot_cannot_run_is_a_measured_miss_not_a_crash():
    """Figs. 10-11's experiment on a path that misses the port: the run completes with why, and
    every claim of the robot fails (so a seed's other results are kept)."""
    from rcmskill import experiments
    from rcmskill.experiments import robot_run
    from rcmskill.learning.result import LearningResult
    from rcmskill.pipeline.config import compose

    cfg = compose(["profile=quick"])
    learned = experiments.learn(cfg)
    path = learned.skill.rollout(learned.start, learned.goal).X[0]  # the demonstrated path
    arm = robot_run.execute(cfg, path)  # it passes the original RCM, not rcm.new
    assert isinstance(arm, robot_run.Unexecuted) and "misses the RCM" in arm.reason
    arrays = ("cost", "rollouts", "spread", "noise", "snapshot_updates", "samples", "means")
    learning = LearningResult(
        **dict.fromkeys(arrays, np.zeros(1)), theta=np.zeros(1), trajectory=path,
        final_cost=0.0, total_rollouts=0, omega=np.zeros((3, 1)), goal=learned.goal,
        converged_at=0,
    )  # fmt: skip
    out = robot_run.outcome(cfg, learned, learning, arm)
    assert out.metrics["executed"] == 0 and "misses the RCM" in out.metrics["robot_error"]
    assert set(out.figures) == {"fig10_robot_snapshots", "fig11_robot_tracking"}
    assert out.claims and not any(c["passed"] for c in out.claims.values())
