"""The app for real: papermill notebooks and the kernel-free runner, one folder per run,
failures, interrupts, sweeps, byte-identical reruns, claims and quiet terminals."""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest
import yaml
from PIL import Image

from rcmskill.pipeline.config import NOTEBOOKS, compose

#: Every test here starts processes (the app, an install, a browser).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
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
    "fig12_learners",
    "fig13_rcm_map",
]
#: What differs from run to run by design: when it ran, and how fast.
VARYING = {"provenance.json", "timings.json"}


def app(cwd: Path, *args: str, module="rcmskill.reproduce", check=True, env=None):
    env = {**os.environ, "RCMSKILL_MULTIRUN": str(cwd / "multirun"), **(env or {})}
    proc = subprocess.run(
        [sys.executable, "-m", module, *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"{module} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
        )
    return proc


def digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("quick")
    proc = app(cwd, "profile=quick", "paths.results=results", check=False)
    assert proc.returncode in (0, 3), proc.stderr[-3000:]  # 3: a claim missed, results written
    return cwd / "results", proc


# -- the whole quick run --------------------------------------------------------------------


@pytest.mark.xdist_group("quick_run")
def test_the_quick_run_makes_every_figure_array_and_metric(quick_run):
    out, proc = quick_run
    for stem in FIGURES:
        for ext in ("png", "pdf"):
            assert (out / "figures" / f"{stem}.{ext}").stat().st_size > 5000, stem
    for stem in NOTEBOOKS.values():
        nb = nbformat.read(out / "notebooks" / f"{stem}.ipynb", as_version=4)
        images = [
            o
            for c in nb.cells
            if c.cell_type == "code"
            for o in c.get("outputs", [])
            if "image/png" in o.get("data", {})
        ]
        assert images, stem  # the figures show in the executed notebook
        text = nbformat.writes(nb)  # the terminal's progress lines stay on the terminal
        assert "elapsed" not in text and " runs, " not in text, stem
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == set(NOTEBOOKS)
    assert metrics["demonstrations"]["n_demonstrations"] == 7
    assert metrics["gmm_basis"]["n_components"] == 10 and metrics["gmm_basis"]["em_iterations"] > 0
    demos = np.load(out / "data" / "demonstrations.npz")
    assert demos["demos"].shape == (7, 1000, 3)
    assert demos["reproductions_eq2_box1"].shape == (20, 1000, 3)
    quick = compose(["profile=quick"]).pi2
    for name, task in (("pi2_original_rcm", quick.original), ("pi2_new_rcm", quick.new)):
        d = np.load(out / "data" / f"{name}.npz")
        assert d["final_trajectory"].shape == (1000, 3)
        assert d["cost"].shape == (task.n_updates,)
        assert d["samples"].shape == (5, task.n_rollouts, 1000, 3)
    arm = np.load(out / "data" / "robot_run.npz")
    for key, shape in (("tip_executed", (1000, 3)), ("q", (1000, 7)), ("torques", (1000, 7))):
        assert arm[key].shape == shape, key
    with Image.open(out / "figures" / "fig10_robot_run.gif") as gif:
        assert gif.n_frames >= 20
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["profile"] == "quick" and cfg["notebooks"] == list(NOTEBOOKS)
    prov = json.loads((out / "provenance.json").read_text())
    assert set(prov["notebooks"]) == set(NOTEBOOKS) and prov["packages"]["numpy"] == np.__version__
    assert prov["command"][:3] == ["python", "-m", "rcmskill.reproduce"]
    assert not list(out.rglob(".cache")) and not (out / ".rcmskill-run").exists()


@pytest.mark.xdist_group("quick_run")
def test_each_task_reaches_its_rcm_and_the_robot_tracks_it(quick_run):
    """The claims the quick profile must meet, within 1 mm (the claims' threshold)."""
    out, _ = quick_run
    m = json.loads((out / "metrics.json").read_text())
    assert m["pi2_original_rcm"]["rcm_passage_mm"] <= 1.0
    assert m["pi2_original_rcm"]["goal_error_mm"] <= 1.0
    assert m["pi2_new_rcm"]["rcm_passage_mm"] <= 1.0 and m["pi2_new_rcm"]["goal_error_mm"] <= 1.0
    assert m["robot_run"]["tip_rms_mm"] <= 1.0 and m["robot_run"]["shaft_rcm_max_mm"] <= 1.0
    assert m["robot_run"]["contacts"] == 0
    for name in ("pi2_new_rcm", "robot_run"):
        assert all(c["passed"] for c in m[name]["claims"].values()), m[name]["claims"]


@pytest.mark.xdist_group("quick_run")
def test_a_missed_claim_is_recorded_printed_and_sets_the_exit_status(quick_run):
    out, proc = quick_run
    m = json.loads((out / "metrics.json").read_text())
    missed = [(n, c) for n, e in m.items() for c, v in e["claims"].items() if not v["passed"]]
    printed = [line for line in proc.stderr.splitlines() if "MISSED" in line]
    assert len(printed) == len(missed)
    assert proc.returncode == (3 if missed else 0)


def test_a_bad_outcome_fails_its_claim_and_the_run(tmp_path):
    args = [
        "profile=quick",
        "notebooks=[pi2_new_rcm]",
        "pi2.new.n_updates=3",
        "pi2.new.compare_per_step=false",
    ]
    proc = app(tmp_path, *args, "paths.results=a", check=False)
    assert proc.returncode == 3, proc.stderr
    assert "MISSED pi2_new_rcm: claim 'passage' failed: rcm_passage_mm" in proc.stderr
    m = json.loads((tmp_path / "a" / "metrics.json").read_text())["pi2_new_rcm"]
    assert m["rcm_passage_mm"] > 1.0 and not m["claims"]["passage"]["passed"]
    # allow_failed_claims: still printed, exit 0 (on a cheaper miss: EM stopped after 2 steps,
    # by the kernel-free runner, whose claims and exit status are the same code's)
    allowed = app(
        tmp_path,
        "gmm_basis",
        "profile=quick",
        "gmm.max_iter=2",
        "paths.results=b",
        "allow_failed_claims=true",
        module="rcmskill.run",
        check=False,
    )
    assert allowed.returncode == 0, allowed.stderr
    assert "MISSED gmm_basis: claim 'em_converged' failed" in allowed.stderr
    m = json.loads((tmp_path / "b" / "metrics.json").read_text())["gmm_basis"]
    assert m["em_converged"] is False and not m["claims"]["em_converged"]["passed"]


# -- the kernel-free runner, reruns ---------------------------------------------------------


@pytest.mark.xdist_group("quick_run")
def test_the_runner_gives_the_notebooks_arrays_and_metrics(quick_run, tmp_path):
    out, _ = quick_run
    proc = app(
        tmp_path,
        "pi2_original_rcm",
        "profile=quick",
        "paths.results=direct",
        module="rcmskill.run",
        check=False,
    )
    assert proc.returncode in (0, 3), proc.stderr
    direct = tmp_path / "direct"
    assert not (direct / "notebooks").exists()
    a, b = (
        np.load(out / "data" / "pi2_original_rcm.npz"),
        np.load(direct / "data" / "pi2_original_rcm.npz"),
    )
    assert a.files == b.files
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    m1 = json.loads((out / "metrics.json").read_text())["pi2_original_rcm"]
    m2 = json.loads((direct / "metrics.json").read_text())["pi2_original_rcm"]
    assert m1 == m2
    assert (direct / "figures" / "fig06_learning_original_rcm.png").read_bytes() == (
        out / "figures" / "fig06_learning_original_rcm.png"
    ).read_bytes()


@pytest.mark.xdist_group("quick_run")
def test_a_rerun_of_the_same_config_is_byte_identical(quick_run, tmp_path):
    out, _ = quick_run
    again = tmp_path / "results"
    shutil.copytree(out, again)
    before = digest(again)
    app(tmp_path, "profile=quick", "paths.results=results", check=False)
    after = digest(again)
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    assert set(changed) <= VARYING, changed


@pytest.mark.xdist_group("quick_run")
def test_a_reader_that_goes_away_stops_the_lines_not_the_run(quick_run, tmp_path):
    """``python -m rcmskill.reproduce ... | head -1``: the pipe closes after the first line. The
    run still completes and merges; nothing of the folder is lost (before: a BrokenPipeError
    in the notebook threads dropped their jobs and a two-notebook folder replaced it)."""
    out, _ = quick_run
    results = tmp_path / "results"
    shutil.copytree(out, results)
    before = digest(results)
    env = {**os.environ, "RCMSKILL_MULTIRUN": str(tmp_path / "multirun")}
    args = ["profile=quick", "notebooks=[demonstrations,gmm_basis]", "paths.results=results"]
    with open(tmp_path / "stderr.txt", "w") as err:
        proc = subprocess.Popen(
            [sys.executable, "-m", "rcmskill.reproduce", *args],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=err,
        )
        first = proc.stdout.readline()
        proc.stdout.close()  # the reader goes away
        status = proc.wait(timeout=900)
    stderr = (tmp_path / "stderr.txt").read_text()
    assert first.startswith(b"[1/2]"), first
    assert status in (0, 3), stderr[-3000:]  # 3: the quick profile misses claims
    assert "Traceback" not in stderr and "BrokenPipe" not in stderr, stderr[-3000:]
    after = digest(results)
    assert set(after) == set(before)  # every file of every notebook is still there
    changed = {k for k in before if before[k] != after[k]}
    assert changed <= VARYING, changed


@pytest.mark.xdist_group("quick_run")
def test_a_partial_rerun_merges_only_into_a_folder_of_the_same_config(quick_run, tmp_path):
    out, _ = quick_run
    results = tmp_path / "results"
    shutil.copytree(out, results)
    before = digest(results)
    # another seed for one notebook: every other notebook reads the seed too -> refused
    proc = app(
        tmp_path,
        "profile=quick",
        "notebooks=[pi2_new_rcm]",
        "seed=3",
        "paths.results=results",
        check=False,
    )
    assert proc.returncode == 1 and "seed: 3 here, 0 there" in proc.stderr
    assert "paths.results=" in proc.stderr and digest(results) == before
    # the same config for one notebook: merged, the others untouched, the config unchanged
    app(tmp_path, "profile=quick", "notebooks=[gmm_basis]", "paths.results=results", check=False)
    after = digest(results)
    changed = {k for k in before if before[k] != after.get(k)}
    assert changed <= VARYING, changed
    # a setting only that notebook reads: merged, and config.yaml says so
    app(
        tmp_path,
        "profile=quick",
        "notebooks=[rcm_map]",
        "rcm_map.grid=[1,2]",
        "paths.results=results",
        check=False,
    )
    cfg = yaml.safe_load((results / "config.yaml").read_text())
    assert cfg["rcm_map"]["grid"] == [1, 2] and cfg["notebooks"] == list(NOTEBOOKS)
    assert json.loads((results / "metrics.json").read_text())["rcm_map"]["n_ports"] == 2
    changed = {k for k in before if before[k] != digest(results).get(k)}
    assert changed and all(
        "rcm_map" in k or k in VARYING or k in ("config.yaml", "metrics.json") for k in changed
    )


@pytest.mark.xdist_group("quick_run")
def test_a_failing_notebook_leaves_the_earlier_results_intact(quick_run, tmp_path):
    out, _ = quick_run
    results = tmp_path / "results"
    shutil.copytree(out, results)
    before = digest(results)
    broken = tmp_path / "broken"
    shutil.copytree(ROOT / "notebooks", broken)
    nb = nbformat.read(broken / "03_gmr_regression.ipynb", as_version=4)
    nb.cells.insert(3, nbformat.v4.new_code_cell("raise RuntimeError('the regression broke')"))
    nbformat.write(nb, broken / "03_gmr_regression.ipynb")
    args = ["profile=quick", f"paths.notebooks={broken}", "notebooks=[gmm_basis,gmr_regression]"]
    proc = app(tmp_path, *args, "paths.results=results", check=False)
    assert proc.returncode == 1
    kept = tmp_path / "results.failed" / "notebooks" / "03_gmr_regression.ipynb"
    assert "the regression broke" in kept.read_text() and "results.failed" in proc.stderr
    assert "results are unchanged" in proc.stderr and digest(results) == before
    assert not list(tmp_path.glob(".results.*"))
    # into a folder that does not exist: no claim about "unchanged" results there
    fresh = app(tmp_path, *args, "paths.results=fresh", check=False)
    assert fresh.returncode == 1 and "nothing was written to fresh" in fresh.stderr
    assert not (tmp_path / "fresh").exists()


# -- validation first -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("pi2.nosie=1", "nosie"),
        ("rcm.new=[-0.345,0.4342,0.10]", "rcm.new"),
        ("demos=file", "demos.path is missing"),
        ("robot.rate=0", "robot.rate"),
    ],
)
def test_bad_settings_are_refused_before_anything_runs(tmp_path, override, named):
    """Through the command line (the messages of every check: tests/test_validate.py)."""
    proc = app(tmp_path, override, "paths.results=out", check=False)
    assert proc.returncode == 1 and named in proc.stderr, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and "???" not in proc.stderr
    assert not (tmp_path / "out").exists() and "queued" not in proc.stdout


@pytest.mark.parametrize(
    ("results", "named"),
    [
        ("notes.txt", "paths.results=notes.txt is a file"),
        ("notes.txt/out", "cannot be a folder: notes.txt is a file"),
        ("/proc/out", "paths.results=/proc/out: cannot write there"),
    ],
)
def test_a_results_path_that_cannot_be_a_folder_is_refused_naming_the_key(tmp_path, results, named):
    (tmp_path / "notes.txt").write_text("a user's file\n")
    proc = app(tmp_path, "+seeed=3", f"paths.results={results}", check=False)
    assert proc.returncode == 1 and "seeed is not a setting" in proc.stderr  # the key first
    proc = app(tmp_path, "notebooks=[gmm_basis]", f"paths.results={results}", check=False)
    assert proc.returncode == 1 and named in proc.stderr, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and "queued" not in proc.stdout
    assert (tmp_path / "notes.txt").read_text() == "a user's file\n"


def test_demonstrations_that_miss_the_rcm_are_refused_naming_the_distance_and_key(tmp_path):
    from rcmskill import demos

    cfg = compose()
    recs = demos.record(
        cfg.demos, rcm=np.array(cfg.rcm.original) + [0.0367, 0, 0], goal=cfg.goal, seed=1
    )
    for i, (t, X) in enumerate(recs):
        demos.save_csv(tmp_path / f"demo{i}.csv", t, X)
    proc = app(tmp_path, "demos=file", f"demos.path={tmp_path}", "paths.results=out", check=False)
    assert proc.returncode == 1 and "from rcm.original=" in proc.stderr
    assert " mm from rcm.original=" in proc.stderr and "rcm.original=null" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_help_shows_the_groups_users_choose_and_no_schemas(tmp_path):
    proc = app(tmp_path, "--help")
    assert re.search(r"profile: +paper, quick", proc.stdout) and "_schema" not in proc.stdout


# -- interrupts, sweeps, a quiet terminal ---------------------------------------------------


def test_a_failing_job_of_a_sweep_leaves_the_others_complete(tmp_path):
    proc = app(tmp_path, "-m", "jobs=1,0", "profile=quick", "notebooks=[gmm_basis]", check=False)
    assert proc.returncode == 1
    jobs = sorted(p for p in (tmp_path / "multirun").glob("*/*/*") if p.is_dir())
    assert len(jobs) == 2
    good, bad = jobs
    assert (good / "results" / "figures" / "fig04_gmm_basis.png").exists()
    marker = json.loads((bad / "FAILED.json").read_text())
    assert marker["job"] == 1 and marker["overrides"][0] == "jobs=0" and "jobs" in marker["error"]
    assert "job 1 (jobs=0" in proc.stderr


def test_a_joblib_sweep_over_two_seeds_gives_each_job_its_results(tmp_path):
    app(
        tmp_path,
        "-m",
        "seed=0,1",
        "hydra/launcher=joblib",
        "profile=quick",
        "notebooks=[gmm_basis]",
    )
    jobs = sorted(p.parent for p in (tmp_path / "multirun").rglob("results/metrics.json"))
    assert len(jobs) == 2
    m = [json.loads((j / "metrics.json").read_text())["gmm_basis"] for j in jobs]
    assert m[0] != m[1]
    assert sorted(yaml.safe_load((j / "config.yaml").read_text())["seed"] for j in jobs) == [0, 1]


@pytest.mark.xdist_group("quick_run")
def test_the_terminal_shows_progress_not_library_noise(quick_run, tmp_path):
    _, proc = quick_run
    text = proc.stdout + proc.stderr
    assert "pybullet build time" not in text and "without encryption" not in text
    assert f"[{len(NOTEBOOKS)}/{len(NOTEBOOKS)}]" in proc.stdout
    verbose = app(
        tmp_path,
        "profile=quick",
        "notebooks=[robot_run]",
        "log_level=debug",
        "paths.results=v",
        check=False,
    )
    assert "pybullet build time" in verbose.stdout + verbose.stderr


def test_a_run_of_one_notebook_exports_the_skill_it_learned(tmp_path):
    """``export/skill.json`` from every run, whichever notebooks it runs: here the new-RCM
    notebook alone, and its task is in the export, read back exactly."""
    from rcmskill.core.export import load_skill

    args = ["profile=quick", "notebooks=[pi2_new_rcm]", "pi2.new.compare_per_step=false"]
    app(tmp_path, *args, "paths.results=one", "allow_failed_claims=true")
    dmp, doc = load_skill(tmp_path / "one" / "export" / "skill.json")
    assert set(doc["tasks"]) == {"new_rcm"}
    task = doc["tasks"]["new_rcm"]
    X = dmp.rollout(task["omega"], task["goal"], doc["start"], scale=doc["forcing_scale"]).X[0]
    with np.load(tmp_path / "one" / "data" / "pi2_new_rcm.npz") as z:
        np.testing.assert_array_equal(X, z["final_trajectory"])


def test_a_job_whose_line_cannot_be_printed_counts_as_failed_not_as_absent(tmp_path):
    """The notebook runner's every job reports: one whose progress line raises (a broken
    pipe) is a failure of that job, and the jobs queued behind it still run (before, the
    worker thread died, its jobs went missing and the app took the rest for success)."""
    from rcmskill.pipeline.kernels import NotebookRunner

    jobs = []
    for k in range(3):
        nb = nbformat.v4.new_notebook()
        nb.metadata["kernelspec"] = {
            "name": "python3",
            "display_name": "Python 3",
            "language": "python",
        }
        nb.cells = [nbformat.v4.new_code_cell(f"x = {k}")]
        nbformat.write(nb, tmp_path / f"nb{k}.ipynb")
        jobs.append((f"nb{k}", tmp_path / f"nb{k}.ipynb", tmp_path / f"out{k}.ipynb", {}))

    def log(text):
        if text.startswith("[1/3]") and "done" in text:
            raise BrokenPipeError(32, "Broken pipe")

    errors = NotebookRunner(1, log, quiet=True).run(jobs)
    assert list(errors) == ["nb0", "nb1", "nb2"]
    assert isinstance(errors["nb0"], BrokenPipeError)
    assert errors["nb1"] is None and errors["nb2"] is None
    assert (tmp_path / "out2.ipynb").exists()


def test_a_ctrl_c_just_before_the_swap_leaves_the_earlier_results_and_no_copy(
    tmp_path, monkeypatch
):
    """An interrupt that lands after the run, before the swap has begun (the window before the
    swap holds Ctrl-C), is an ordinary interrupt: the earlier results stay, the working copy
    goes, and nothing claims the results were written (seen once in some 14 tries)."""
    from omegaconf import OmegaConf

    from rcmskill.pipeline import app as app_mod
    from rcmskill.pipeline import results as res

    monkeypatch.chdir(tmp_path)
    node = OmegaConf.structured(
        compose(["profile=quick", "notebooks=[gmm_basis]", "paths.results=out"])
    )
    assert app_mod._run(node, mode="direct", prog="t", log=lambda s: None) == 0
    before = digest(tmp_path / "out")

    def interrupted(work, final):
        raise KeyboardInterrupt

    monkeypatch.setattr(res, "commit", interrupted)
    with pytest.raises(KeyboardInterrupt) as e:
        app_mod._run(node, mode="direct", prog="t", log=lambda s: None)
    assert not isinstance(e.value, app_mod.InterruptedAfterWriting)
    assert digest(tmp_path / "out") == before
    assert not list(tmp_path.glob(".out.staging-*"))


def test_a_folder_the_app_did_not_write_is_refused_not_replaced(tmp_path):
    """A folder with a config.yaml of its own (any Hydra project), the launch folder itself, or
    a folder another run is writing: refused, naming why, and nothing of it touched."""
    project = tmp_path / "myproj"
    (project / "src").mkdir(parents=True)
    (project / "config.yaml").write_text("lr: 0.1\n")
    (project / "notes.txt").write_text("my notes\n")
    before = digest(project)
    proc = app(tmp_path, "notebooks=[gmm_basis]", "paths.results=myproj", check=False)
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert "files a run does not write (notes.txt, src)" in proc.stderr
    proc = app(project, "notebooks=[gmm_basis]", "paths.results=.", check=False)
    assert proc.returncode == 1 and "the folder this command runs in" in proc.stderr
    assert digest(project) == before and not list(tmp_path.glob(".myproj.*"))

    from rcmskill.pipeline import results as res

    with res.Hold(tmp_path / "busy"):  # as another run would hold it
        proc = app(tmp_path, "notebooks=[gmm_basis]", "paths.results=busy", check=False)
    assert proc.returncode == 1 and f"another run (pid {os.getpid()})" in proc.stderr
    assert not (tmp_path / "busy").exists() and "Traceback" not in proc.stderr
