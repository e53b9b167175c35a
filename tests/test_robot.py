"""Tests of rcmskill.robot: the arms, the RCM inverse kinematics, the physics run, the renders."""

from __future__ import annotations

import json
import re
from math import factorial
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
from scipy.optimize import minimize_scalar

from rcmskill import paper, robot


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


START, GOAL = paper.default_start(paper.P_RCM), paper.default_goal(paper.P_RCM)
PATHS = {
    "a": (min_jerk_via(START, paper.P_RCM, GOAL), paper.P_RCM),  # straight puncture
    "b": (min_jerk_via(START, paper.P_RCM_NEW, GOAL), paper.P_RCM_NEW),  # oblique, new RCM
}


@pytest.fixture(scope="module")
def run_b():
    return robot.run(*PATHS["b"], robot="lwr4plus")


def _link(model, name):
    for j in range(p.getNumJoints(model.body, physicsClientId=model.client)):
        if p.getJointInfo(model.body, j, physicsClientId=model.client)[12].decode() == name:
            return np.array(
                p.getLinkState(
                    model.body, j, computeForwardKinematics=1, physicsClientId=model.client
                )[4]
            )
    raise KeyError(name)


def test_lwr4plus_urdf_lengths_axes_and_limits():
    with robot.bullet() as c:
        m = robot.load_robot(c, "lwr4plus", tool_length=0.2)
        info = [p.getJointInfo(m.body, j, physicsClientId=c) for j in m.joints]
        assert len(m.joints) == 7 and all(i[2] == p.JOINT_REVOLUTE for i in info)
        limits = np.degrees(m.q_limits)
        np.testing.assert_allclose(limits[:, 1], [170, 120, 170, 120, 170, 120, 170], atol=1e-6)
        np.testing.assert_allclose(limits[:, 0], -limits[:, 1])
        m.set_q(np.zeros(7))
        # straight up: shoulder (A2), elbow (A4), wrist (A6), flange, tip
        heights = np.cumsum(paper.LWR_LINKS)  # 0.3105, 0.7105, 1.1005, 1.1785 m
        names = ("lwr_link_2", "lwr_link_4", "lwr_link_6", "lwr_flange")
        for name, z in zip(names, heights, strict=True):
            np.testing.assert_allclose(_link(m, name), [0.0, 0.0, z], atol=1e-6)
        tip, axis = m.tip_pose()
        np.testing.assert_allclose(tip, [0.0, 0.0, 1.1785 + 0.2], atol=1e-6)
        assert heights[-1] == pytest.approx(1.1785)
        np.testing.assert_allclose(axis, [0.0, 0.0, 1.0], atol=1e-6)
        axes = np.array([i[13] for i in info])  # all frames are aligned at the zero pose
        np.testing.assert_allclose(
            axes, [[0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1]]
        )


def test_iiwa_loads_with_the_same_tool():
    with robot.bullet() as c:
        m = robot.load_robot(c, "iiwa", tool_length=0.25)
        assert len(m.joints) == 7
        tip, axis = m.tip_pose(np.zeros(7))
        # LBR iiwa 14 R820: 0.36 + 0.42 + 0.4 + 0.126 m to the flange
        np.testing.assert_allclose(tip, [0.0, 0.0, 1.306 + 0.25], atol=1e-6)
        np.testing.assert_allclose(axis, [0.0, 0.0, 1.0], atol=1e-6)
        with pytest.raises(ValueError, match="robot must be one of"):
            robot.load_robot(c, "ur5")


@pytest.mark.parametrize("name", ["lwr4plus", "iiwa"])
def test_ik_reaches_random_targets_through_random_rcms(name):
    rng = np.random.default_rng(7)
    with robot.bullet() as c:
        m = robot.load_robot(c, name, tool_length=0.25)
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
            assert np.linalg.norm(tip - target) < 1e-3
            along = (tip - rcm) @ u
            assert 0.0 < along < 0.25  # the RCM lies on the shaft ...
            assert np.linalg.norm(tip - rcm - along * u) < 1e-3  # ... within 1 mm
            assert np.all(q >= lo) and np.all(q <= hi)


def test_unreachable_target_names_sample_and_distance():
    with robot.bullet() as c:
        m = robot.load_robot(c, "lwr4plus")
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
    inside = inserted & (d > 1e-3)
    np.testing.assert_allclose(axes[inside], (X[inside] - rcm) / d[inside, None], atol=1e-9)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))]
    aiming = ~inserted & (s > s[k[0]] - 0.03) & (d > 1e-3)
    assert aiming.sum() > 10
    np.testing.assert_allclose(axes[aiming], (rcm - X[aiming]) / d[aiming, None], atol=1e-6)
    turn = np.degrees(np.arccos(np.clip(np.sum(axes[1:] * axes[:-1], axis=1), -1.0, 1.0)))
    assert turn.max() < 0.5  # nothing turns abruptly (deg per sample)


def test_phantom_has_an_open_port_in_a_closed_upper_wall():
    rcm, goal = paper.P_RCM_NEW, paper.default_goal(paper.P_RCM)
    with robot.bullet() as c:
        scene = robot.build_scene(c, rcm, goal, port_width=0.02)
        down = np.array([0.0, 0.0, 0.1])
        through = p.rayTest((rcm + down).tolist(), (rcm - down / 2).tolist(), physicsClientId=c)
        assert through[0][0] == -1  # the port is open
        for offset in ([0.02, 0, 0], [0, -0.02, 0], [-0.08, 0, 0]):
            a = rcm + offset
            hit = p.rayTest((a + down).tolist(), (a - down / 2).tolist(), physicsClientId=c)[0]
            assert hit[0] == scene["phantom"]
            assert abs(hit[3][2] - (rcm[2] + 0.005)) < 1e-4  # the wall's top, at the RCM
        up = p.rayTest(goal.tolist(), (goal + [0.0, 0.0, 1.0]).tolist(), physicsClientId=c)[0]
        assert up[0] == scene["phantom"]  # the goal lies under the wall, in the cavity
        with pytest.raises(ValueError, match="cavity"):
            robot.build_scene(c, rcm, rcm + [0.0, 0.0, 0.05])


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
    assert np.all(np.abs(run_b.torques) <= run_b.torque_limits + 1e-6)
    # the tool really pivots: it turns by tens of degrees while it stays in the port
    a = run_b.tool_axis[run_b.inserted]
    assert np.degrees(np.arccos(a[0] @ a[-1])) > 20.0
    # the speed (real-time factor) is a measurement, not a test: python -m rcmskill.bench
    assert m["realtime_factor"] > 0


@pytest.mark.parametrize("name, case", [("lwr4plus", "a"), ("iiwa", "b")])
def test_run_tracks_and_keeps_the_shaft_in_the_port(name, case):
    m = robot.run(*PATHS[case], robot=name).metrics()
    assert m["tip_rms_mm"] <= 1.0
    assert m["shaft_rcm_max_mm"] <= 1.0
    assert m["joint_margin_deg"] > 0.0
    assert m["contacts"] == 0


def test_run_tells_shaft_contacts_from_arm_contacts():
    X, rcm = PATHS["b"]
    narrow = robot.run(X, rcm, port_width=0.007).metrics()  # the oblique shaft rubs the rim
    assert narrow["shaft_contacts"] > 0 and narrow["contacts"] == 0
    short = robot.run(X, rcm, tool_length=0.06).metrics()  # the wrist has to enter the port
    assert short["contacts"] > 0


def test_run_validates_its_inputs():
    X, rcm = PATHS["a"]
    with pytest.raises(ValueError, match="path must have shape"):
        robot.run(X[:, :2], rcm)
    with pytest.raises(ValueError, match="rcm must have shape"):
        robot.run(X, rcm[:2])
    with pytest.raises(ValueError, match="misses the RCM by 20.00 mm"):
        robot.run(X, rcm + [0.02, 0.0, 0.0])
    with pytest.raises(ValueError, match="rate"):
        robot.run(X, rcm, rate=0.0)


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


@pytest.mark.parametrize(
    ("option", "value", "match"),
    [
        ("robot", "ur5", "robot must be one of"),
        ("tool_length", 0.0, "tool_length"),
        ("tool_diameter", 0.03, "smaller than port_width"),
        ("rate", -1.0, "rate must be positive"),
        ("substeps", 1.5, "substeps must be a positive integer"),
    ],
)
def test_check_options_names_the_bad_setting(option, value, match):
    good = dict(robot="lwr4plus", tool_length=0.25, tool_diameter=0.006, rate=50.0, substeps=20)
    robot.check_options(**good)
    with pytest.raises(ValueError, match=match):
        robot.check_options(**{**good, option: value})


@pytest.fixture(scope="module")
def learned_run():
    """The paper profile's robot run, as notebook 06 makes it (seed 0)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from rcmskill import pipeline
    from rcmskill.config import register

    register()
    conf = str(Path(__file__).resolve().parents[1] / "conf")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        cfg = OmegaConf.to_container(compose("config"), resolve=True)
    learned = pipeline.learn(
        cfg["demos"], cfg["dmp"], cfg["gmm"], cfg["rcm"], cfg["goal"], cfg["start"], cfg["seed"]
    )
    return pipeline.robot_run(learned, cfg["pi2"], cfg["rcm"], cfg["robot"], cfg["seed"])


def test_the_learned_path_is_executed_within_the_acceptance_numbers(learned_run):
    learning, run = learned_run
    np.testing.assert_array_equal(run.tip_planned, learning.trajectory)
    np.testing.assert_allclose(run.rcm, paper.P_RCM_NEW)
    m = run.metrics()
    assert m["tip_rms_mm"] <= 1.0
    assert m["shaft_rcm_max_mm"] <= 1.0
    assert np.all(run.q > run.q_limits[:, 0]) and np.all(run.q < run.q_limits[:, 1])
    assert m["contacts"] == 0
    # PyBullet caps the motor torques at the limits; the test is that they never get near them
    assert np.abs(run.torques / run.torque_limits).max() < 0.8
    # the shaft enters the port: inserted samples lie below the wall's top
    assert np.all(run.tip_executed[run.inserted, 2] < paper.P_RCM_NEW[2] + 0.005)
