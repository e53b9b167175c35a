"""The Hydra + papermill pipeline: configs, notebooks, the whole quick run, sweeps, failures."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import numpy as np
import papermill
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from PIL import Image

from rcmskill.config import NOTEBOOKS, register
from rcmskill.reproduce import EXTRA_PARAMETERS

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
FIGURES = [
    "fig02_demonstrations",
    "fig03_reproductions",
    "fig04_gmm_basis",
    "fig05_gmr_regression",
    "fig06_learning_original_rcm",
    "fig07_learning_new_rcm",
    "fig08_last_samples_new_rcm",
    "fig09_cost_new_rcm",
    "fig10_robot_snapshots",
    "fig11_robot_tracking",
]

register()


def composed(*overrides: str) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return OmegaConf.to_container(compose("config", overrides=list(overrides)), resolve=True)


def reproduce(cwd: Path, *overrides: str, check: bool = True) -> subprocess.CompletedProcess:
    env = {**os.environ, "RCMSKILL_MULTIRUN": str(cwd / "multirun")}
    proc = subprocess.run(
        [sys.executable, "-m", "rcmskill.reproduce", *overrides],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"reproduce failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


# -- configs and notebooks ------------------------------------------------------------


@pytest.mark.parametrize("profile", ["paper", "quick"])
@pytest.mark.parametrize("robot", ["lwr4plus", "iiwa"])
@pytest.mark.parametrize("demos", ["synthetic", "file"])
def test_every_config_composes(profile, robot, demos):
    extra = ["demos.path=some/where.csv"] if demos == "file" else []
    cfg = composed(f"profile={profile}", f"robot={robot}", f"demos={demos}", *extra)
    assert cfg["profile"] == profile and cfg["robot"]["name"] == robot
    assert cfg["demos"]["kind"] == demos
    assert cfg["notebooks"] == list(NOTEBOOKS)


def test_quick_profile_changes_only_what_it_says():
    paper, quick = composed(), composed("profile=quick")
    assert quick["pi2"]["new"]["n_updates"] < paper["pi2"]["new"]["n_updates"]
    for key in ("demos", "dmp", "gmm", "rcm", "goal", "seed", "reproduction"):
        assert quick[key] == paper[key]


@pytest.mark.parametrize(
    "override", ["pi2.nosie=1", "dmp.n_basis=many", "rcm.orignal=[0,0,0]", "profile=fast"]
)
def test_a_misspelt_or_ill_typed_override_fails_naming_it(override):
    with pytest.raises(Exception, match=override.split("=")[0].split(".")[-1]):
        composed(override)


def test_the_command_line_refuses_a_misspelt_key_before_writing(tmp_path):
    proc = reproduce(tmp_path, "pi2.nosie=1", "paths.results=out", check=False)
    assert proc.returncode != 0 and "nosie" in proc.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("rcm.new=[3.0,0.0,0.0]", "rcm.new"),
        ("pi2.new.noise=-1", "noise"),
        ("notebooks=[fig_everything]", "fig_everything"),
        ("pi2.new.n_rollouts=1", "n_rollouts"),
        ("robot.name=ur5", "robot.name"),
        ("robot.image=[480]", "robot.image"),
        ("robot.frames=1", "robot.frames"),
        ("robot.rate=0", "robot.rate"),
    ],
)
def test_bad_settings_are_refused_before_anything_is_written(tmp_path, override, named):
    proc = reproduce(tmp_path, override, "paths.results=out", check=False)
    assert proc.returncode != 0 and named in proc.stderr
    assert not (tmp_path / "out").exists()


def test_a_bad_demonstration_file_is_refused_naming_it(tmp_path):
    bad = tmp_path / "demo1.csv"
    bad.write_text("t,x,y,z\n0.0,0.1,0.2,0.3\n0.001,0.1,nan,0.3\n")
    proc = reproduce(tmp_path, "demos=file", f"demos.path={bad}", "paths.results=out", check=False)
    assert proc.returncode != 0 and "demo1.csv" in proc.stderr and "line 3" in proc.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", list(NOTEBOOKS))
def test_notebook_parameters_match_the_schema_and_the_paper_profile(name):
    path = ROOT / "notebooks" / f"{NOTEBOOKS[name]}.ipynb"
    declared = papermill.inspect_notebook(str(path))
    cfg = composed()
    assert set(declared) <= set(cfg) | set(EXTRA_PARAMETERS)
    # the defaults the notebook runs with in JupyterLab are the paper profile's values
    nb = nbformat.read(path, as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    values: dict = {}
    exec(cell.source, {}, values)  # noqa: S102 - the notebook's own literal assignments
    for key in declared:
        if key in cfg:
            assert values[key] == cfg[key], key


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=str)
def test_notebooks_are_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None


# -- the pipeline, for real --------------------------------------------------------------


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("quick")
    proc = reproduce(cwd, "profile=quick", "paths.results=results")
    return cwd / "results", proc


def test_quick_pipeline_makes_every_figure_array_and_metric(quick_run):
    out, proc = quick_run
    for stem in FIGURES:
        for ext in ("png", "pdf"):
            f = out / "figures" / f"{stem}.{ext}"
            assert f.stat().st_size > 5000, f
    for stem in NOTEBOOKS.values():
        nb = nbformat.read(out / "notebooks" / f"{stem}.ipynb", as_version=4)
        assert any(c.get("outputs") for c in nb.cells if c.cell_type == "code")
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == set(NOTEBOOKS)
    assert metrics["demonstrations"]["n_demonstrations"] == 7
    assert metrics["demonstrations"]["reproduction_rcm_passage_mm"] < 1.0
    assert metrics["gmm_basis"]["n_components"] == 10 and metrics["gmm_basis"]["em_iterations"] > 0
    assert metrics["pi2_new_rcm"]["initial_rcm_passage_mm"] > 50.0
    assert metrics["pi2_new_rcm"]["cost_ratio"] < 1.0
    demos = np.load(out / "data" / "demonstrations.npz")
    assert demos["demos"].shape == (7, 1000, 3) and demos["rcm"].shape == (3,)
    assert demos["reproductions"].shape == (20, 1000, 3) and demos["goal"].shape == (3,)
    quick = composed("profile=quick")["pi2"]
    for name, rcm_key in (("pi2_original_rcm", "original"), ("pi2_new_rcm", "new")):
        d = np.load(out / "data" / f"{name}.npz")
        assert d["final_trajectory"].shape == (1000, 3)
        np.testing.assert_allclose(d["rcm"], composed()["rcm"][rcm_key])
        task = quick[rcm_key]
        assert d["cost"].shape == (task["n_updates"],) and d["goal"].shape == (3,)
        assert d["samples"].shape == (5, task["n_rollouts"], 1000, 3)
    arm = np.load(out / "data" / "robot_run.npz")
    n = 1000
    for key, shape in (
        ("tip_planned", (n, 3)),
        ("tip_executed", (n, 3)),
        ("tool_axis", (n, 3)),
        ("inserted", (n,)),
        ("rcm", (3,)),
        ("q", (n, 7)),
        ("q_limits", (7, 2)),
    ):
        assert arm[key].shape == shape, key
    assert arm["inserted"].dtype == bool and arm["inserted"].any() and not arm["inserted"].all()
    np.testing.assert_allclose(np.linalg.norm(arm["tool_axis"], axis=1), 1.0, atol=1e-6)
    assert np.all(np.abs(arm["q_limits"]) < 3.2)  # radians
    with Image.open(out / "figures" / "fig10_robot_run.gif") as gif:
        # Pillow merges identical consecutive frames (the arm resting at the goal)
        assert composed()["robot"]["frames"] // 2 <= gif.n_frames <= composed()["robot"]["frames"]
    robot_metrics = metrics["robot_run"]
    for key in (
        "tip_rms_mm",
        "tip_max_mm",
        "shaft_rcm_max_mm",
        "joint_margin_deg",
        "contacts",
        "realtime_factor",
    ):
        assert np.isfinite(robot_metrics[key]), key
    assert robot_metrics["tip_rms_mm"] < 1.0 and robot_metrics["contacts"] == 0
    cfg = OmegaConf.load(out / "config.yaml")
    assert cfg.profile == "quick"
    assert f"[{len(NOTEBOOKS)}/{len(NOTEBOOKS)}]" in proc.stdout


def test_the_same_seed_gives_identical_metrics_and_arrays(quick_run, tmp_path):
    out, _ = quick_run
    again = reproduce(
        tmp_path, "profile=quick", "paths.results=again", "notebooks=[demonstrations,pi2_new_rcm]"
    )
    assert again.returncode == 0
    m1 = json.loads((out / "metrics.json").read_text())
    m2 = json.loads((tmp_path / "again" / "metrics.json").read_text())
    for name in ("demonstrations", "pi2_new_rcm"):
        assert m1[name] == m2[name]
        a, b = (
            np.load(out / "data" / f"{name}.npz"),
            np.load(tmp_path / "again" / "data" / f"{name}.npz"),
        )
        assert set(a.files) == set(b.files)
        for key in a.files:
            np.testing.assert_array_equal(a[key], b[key])


def test_a_rerun_of_one_notebook_keeps_the_others(quick_run, tmp_path):
    import shutil

    out, _ = quick_run
    copy = tmp_path / "results"
    shutil.copytree(out, copy)
    before = digest(copy)
    reproduce(tmp_path, "profile=quick", "paths.results=results", "notebooks=[gmm_basis]", "seed=5")
    after = digest(copy)
    changed = {k for k in before if before[k] != after.get(k)}
    assert "figures/fig04_gmm_basis.png" in changed and "data/gmm_basis.npz" in changed
    assert not any(k.startswith(("figures/fig02", "data/pi2", "notebooks/05")) for k in changed)
    metrics = json.loads((copy / "metrics.json").read_text())
    assert set(metrics) == set(NOTEBOOKS)


def test_a_failing_notebook_leaves_the_earlier_results_intact(quick_run, tmp_path):
    import shutil

    out, _ = quick_run
    results = tmp_path / "results"
    shutil.copytree(out, results)
    before = digest(results)
    broken = tmp_path / "broken"
    shutil.copytree(ROOT / "notebooks", broken)
    nb = nbformat.read(broken / "03_gmr_regression.ipynb", as_version=4)
    nb.cells.insert(3, nbformat.v4.new_code_cell("raise RuntimeError('the regression broke')"))
    nbformat.write(nb, broken / "03_gmr_regression.ipynb")
    proc = reproduce(
        tmp_path,
        "profile=quick",
        "paths.results=results",
        f"paths.notebooks={broken}",
        "notebooks=[gmm_basis,gmr_regression]",
        "seed=7",
        check=False,
    )
    assert proc.returncode != 0
    kept = tmp_path / "results.failed" / "notebooks" / "03_gmr_regression.ipynb"
    assert str(kept) in proc.stderr
    assert "the regression broke" in kept.read_text()
    assert digest(results) == before
    assert not list(tmp_path.glob(".results.staging-*"))


def test_a_joblib_multirun_over_two_seeds_gives_each_job_its_results(tmp_path):
    proc = reproduce(
        tmp_path,
        "-m",
        "seed=0,1",
        "hydra/launcher=joblib",
        "profile=quick",
        "notebooks=[gmm_basis]",
    )
    jobs = sorted(p.parent.parent for p in (tmp_path / "multirun").rglob("results/metrics.json"))
    assert len(jobs) == 2, proc.stdout
    m = [json.loads((j / "results" / "metrics.json").read_text())["gmm_basis"] for j in jobs]
    assert m[0] != m[1]  # different seeds, different demonstrations
    for j in jobs:
        assert (j / "results" / "figures" / "fig04_gmm_basis.png").exists()
        assert OmegaConf.load(j / "results" / "config.yaml").seed in (0, 1)
