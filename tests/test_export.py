"""The exported skill and robot trajectory, read back by the project and by an independent
implementation; real recordings in another frame and unit."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from rcmskill import demos, experiments
from rcmskill.core import export
from rcmskill.core.dmp import DMP
from rcmskill.core.skill import learn_skill
from rcmskill.experiments import gmm_basis, gmr_regression, pi2_new_rcm, pi2_original_rcm
from rcmskill.pipeline import results
from rcmskill.pipeline.config import compose
from rcmskill.pipeline.export import write_skill

# the module's fixtures are computed once, on one worker (xdist)
pytestmark = pytest.mark.xdist_group("export")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    cfg = compose(["profile=quick", "pi2.new.compare_per_step=false"])
    folder = tmp_path_factory.mktemp("export")
    cache = folder / ".cache"
    learned = experiments.learn(cfg, cache)
    results.save(folder, gmr_regression.outcome(cfg, learned))
    results.save(folder, gmm_basis.outcome(cfg, learned))
    run = pi2_original_rcm.learn_original(cfg, learned)
    control = pi2_original_rcm.learn_original(cfg, learned, control=True)
    results.save(folder, pi2_original_rcm.outcome(cfg, learned, run, control))
    new = experiments.learn_new_rcm(cfg, learned, cache)
    opt = {"cost": 1.0, "path": new.trajectory}  # the yardstick is not what is tested here
    results.save(folder, pi2_new_rcm.outcome(cfg, learned, new, None, opt))
    return cfg, write_skill(folder, cfg, cache), {"original_rcm": run, "new_rcm": new}


def test_the_skill_file_is_documented_and_versioned(exported):
    _, path, _ = exported
    doc = json.loads(path.read_text())
    assert doc["schema"] == export.SCHEMA
    for key in ("dmp", "basis", "forcing_scale", "start", "goal", "omega", "tasks", "forcing_gmm"):
        assert key in doc, key
    assert set(doc["dmp"]) >= {"n_steps", "dt", "k_p", "k_v", "alpha_s"}
    assert doc["basis"]["kind"] == "normalised_gaussian_times_phase"
    assert len(doc["basis"]["centers"]) == len(doc["basis"]["sigmas"]) == len(doc["omega"][0])
    assert set(doc["tasks"]) == {"original_rcm", "new_rcm"}
    assert np.asarray(doc["forcing_gmm"]["covariances"]).shape == (10, 4, 4)


def test_loading_it_reproduces_every_saved_path_exactly(exported):
    _, path, runs = exported
    dmp, doc = export.load_skill(path)
    for name, run in runs.items():
        task = doc["tasks"][name]
        X = dmp.rollout(task["omega"], task["goal"], doc["start"], scale=doc["forcing_scale"]).X[0]
        np.testing.assert_array_equal(X, run.trajectory, err_msg=name)
        np.testing.assert_array_equal(np.asarray(task["final_trajectory"]), run.trajectory)


def test_an_independent_implementation_reproduces_them_to_a_nanometre(exported):
    """export.rollout uses the document and numpy alone: the formulas of the README."""
    _, path, runs = exported
    doc = json.loads(path.read_text())
    for name, run in runs.items():
        task = doc["tasks"][name]
        X = export.rollout(doc, task["omega"], task["goal"])
        assert np.abs(X - run.trajectory).max() < 1e-9, name
    with pytest.raises(ValueError, match="schema"):
        export.rollout({**doc, "schema": "other/9"})


def test_a_run_without_the_skill_notebooks_exports_the_skill_and_its_tasks(exported, tmp_path):
    """Only what the run's cache holds (a run of ``robot_run`` alone): the skill is the same
    as the full run's, the new-RCM task is read from the cache; nothing at all: the skill."""
    import shutil

    cfg, full, runs = exported
    folder = tmp_path / "robot_only"
    shutil.copytree(full.parents[1] / ".cache", folder / ".cache")
    path = write_skill(folder, cfg, folder / ".cache")
    doc, whole = json.loads(path.read_text()), json.loads(full.read_text())
    assert set(doc["tasks"]) == {"new_rcm"}
    for key in ("omega", "start", "goal", "forcing_gmm", "basis", "dmp"):
        assert doc[key] == whole[key], key
    dmp, doc = export.load_skill(path)
    task = doc["tasks"]["new_rcm"]
    X = dmp.rollout(task["omega"], task["goal"], doc["start"], scale=doc["forcing_scale"]).X[0]
    np.testing.assert_array_equal(X, runs["new_rcm"].trajectory)
    bare = write_skill(tmp_path / "bare", cfg)  # no cache, no arrays: the skill is learned
    assert json.loads(bare.read_text())["omega"] == whole["omega"]
    assert json.loads(bare.read_text())["tasks"] == {}


def test_the_exported_robot_reproduces_the_executed_tip(tmp_path):
    from rcmskill.sim import robot
    from rcmskill.sim.phantom import Phantom
    from rcmskill.sim.robot.model import pybullet as p

    cfg = compose()
    with np.load(Path(__file__).resolve().parents[1] / "results" / "data" / "robot_run.npz") as z:
        path = z["tip_planned"]
    arm = robot.run(
        path, cfg.rcm.new, phantom=Phantom(cfg.rcm.original, cfg.phantom), settings=cfg.robot
    )
    for rel, content in robot.robot_files(arm).items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(content) if isinstance(content, str) else (
            tmp_path / rel
        ).write_bytes(content)
    with open(tmp_path / "export" / "joint_trajectory.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == [
        "t",
        *(f"q{i}" for i in range(1, 8)),
        *(f"qd{i}" for i in range(1, 8)),
        *(f"tau{i}" for i in range(1, 8)),
    ]
    q = np.array(rows[1:], dtype=float)[:, 1:8]
    np.testing.assert_allclose(np.diff(np.array(rows[1:], dtype=float)[:, 0]), 1 / cfg.robot.rate)
    tip = np.loadtxt(tmp_path / "export" / "tip_path.csv", delimiter=",", skiprows=1)
    with robot.bullet() as c:
        body = p.loadURDF(
            str(tmp_path / "export" / "robot.urdf"), useFixedBase=True, physicsClientId=c
        )
        info = [
            p.getJointInfo(body, j, physicsClientId=c)
            for j in range(p.getNumJoints(body, physicsClientId=c))
        ]
        joints = [i[0] for i in info if i[2] == p.JOINT_REVOLUTE]
        link = next(i[0] for i in info if i[12].decode() == "tool_tip")
        got = []
        for qk in q[::25]:
            for j, v in zip(joints, qk, strict=True):
                p.resetJointState(body, j, v, physicsClientId=c)
            got.append(p.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=c)[4])
    assert np.abs(np.asarray(got) - tip[::25, 4:7]).max() < 1e-4


def test_recordings_in_millimetres_in_a_rotated_frame_give_the_same_skill(tmp_path):
    cfg = compose()
    X = demos.synthesize(cfg.demos, rcm=cfg.rcm.original, goal=cfg.goal, seed=0)
    angle = np.radians(30.0)
    R = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    p = np.array([0.1, -0.2, 0.05])  # the sensor frame's origin in the base frame, m
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, 1e3 * p  # the translation in the recording's units
    sensor_mm = 1e3 * (X - p) @ R  # base = R sensor + p
    np.savez(tmp_path / "recorded.npz", X=sensor_mm, t=np.arange(1000) / 1000.0)
    loaded = demos.load(
        tmp_path / "recorded.npz", 1000, rate=1000.0, units="mm", transform=T.tolist()
    )
    np.testing.assert_allclose(loaded, X, atol=1e-12)
    # through the config, with the right keys, the same skill
    over = [
        "demos=file",
        f"demos.path={tmp_path / 'recorded.npz'}",
        "demos.units=mm",
        f"demos.transform={json.dumps(T.tolist())}",
    ]
    cfg_file = compose(over)
    a = experiments.learn(cfg_file).skill
    b = learn_skill(
        X,
        dmp=DMP.from_settings(cfg.dmp, 1000),
        settings=cfg.gmm,
        goal=np.asarray(cfg.goal),
        seed=experiments.seeds(cfg.seed)["gmm"],
    )
    np.testing.assert_allclose(a.omega, b.omega, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(a.forcing.means, b.forcing.means, rtol=1e-6, atol=1e-9)
    quat = [*(1e3 * p), 0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)]
    again = demos.load(tmp_path / "recorded.npz", 1000, rate=1000.0, units="mm", transform=quat)
    np.testing.assert_allclose(again, X, atol=1e-12)
