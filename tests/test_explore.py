"""The explore view without a browser: the choice's path is the runner's, a newer choice
cancels an older one, every port is valid, and any results folder can be drawn in 3-D."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from rcmskill.experiments.explore import Choice, Explorer
from rcmskill.figures import interactive
from rcmskill.figures.interactive import TRACES
from rcmskill.pipeline import explore
from rcmskill.pipeline.config import compose
from rcmskill.pipeline.validate import check


@pytest.fixture(scope="module")
def cfg():
    return check(compose(["profile=quick"]))


@pytest.fixture(scope="module")
def view(cfg):
    return explore.app(cfg)


def test_every_choice_of_the_sliders_is_a_port_on_the_wall(cfg):
    e = Explorer(cfg)
    ex, ey = cfg.rcm_map.extent
    for dx in (-ex, 0.0, ex):
        for dy in (-ey, 0.0, ey):
            port = e.port((dx, dy))
            e.phantom.check_port(port, "port")  # raises if not a valid port
            np.testing.assert_allclose(port[:2], np.asarray(cfg.rcm.original)[:2] + (dx, dy))
    with pytest.raises(ValueError, match="rcm_map.extent"):
        e.port((ex + 0.01, 0.0))
    with pytest.raises(ValueError, match=r"offset=\[nan, 0.0\] must be two numbers within"):
        e.port((float("nan"), 0.0))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"seed": -1}, r"seed=-1 must be an integer in \[0, 2\*\*63\)"),
        ({"seed": 1.5}, r"seed=1.5 must be an integer"),
        ({"seed": 2**64}, r"must be an integer in \[0, 2\*\*63\)"),
        ({"learner": "pi2", "budget": 0}, r"budget=0 must be an integer >= 40 for pi2"),
        ({"learner": "pi2", "budget": -5}, r"budget=-5 must be an integer >= 40"),
        ({"learner": "newton"}, r"learner='newton' must be one of"),
    ],
)
def test_a_bad_choice_is_refused_naming_it(cfg, changes, message):
    """Before anything is computed (before: a pi2 budget of 0 ran one update and a negative
    seed met numpy's bare message)."""
    with pytest.raises(ValueError, match=message):
        Explorer(cfg).compute(Choice((0.0, 0.0), **changes))


@pytest.mark.slow  # the view's first choice: a skill, an optimum, a robot run
def test_the_first_choice_is_drawn_with_its_numbers(view, cfg):
    names = [t.name for t in view.figure.data]
    assert tuple(names[: len(TRACES)]) == TRACES
    assert names[-3:] == ["before", "optimum", "adapted"]
    adapted = next(t for t in view.figure.data if t.name == "adapted")
    np.testing.assert_array_equal(np.asarray(adapted.x[:-1], float), view.result.path[:, 0])
    n = view.result.numbers
    assert view.result.choice.learner == "optimum" and n["cost_over_optimum"] == 1.0
    np.testing.assert_allclose(view.result.port, cfg.rcm.new, atol=1e-4)  # the paper's new port
    assert n["passage_mm"] < 1.0 and n["robot"] is True, n
    assert "passage (mm)" in view.numbers.value and "executes it" in view.numbers.value
    assert "color:#c00" not in view.status.value


@pytest.mark.slow  # the view's first choice: a skill, an optimum, a robot run
def test_the_robot_button_draws_the_arm_from_its_link_frames(view):
    run = view.result.robot
    view.show_robot.value = True
    robot = next(t for t in view.figure.data if t.name == "robot")
    xs = [x for x in robot.x if x is not None]
    n_links = run.link_poses.shape[1]
    assert len(xs) == 4 * (n_links + 2)  # four samples: base, every link frame, the tip
    first = np.asarray(robot.x[1 : n_links + 1], float)
    assert np.isin(np.round(first, 12), np.round(run.link_poses[:, :, 0], 12)).all()
    scene = view.figure.layout.scene
    for axis in (scene.xaxis, scene.yaxis, scene.zaxis):  # the view takes in the arm's base
        assert axis.range[0] <= 0.0 <= axis.range[1]
    view.show_robot.value = False
    assert len(next(t for t in view.figure.data if t.name == "robot").x) == 0
    assert not scene.xaxis.range[0] <= 0.0 <= scene.xaxis.range[1]  # back to the paths


def test_a_scene_opens_on_what_it_draws_but_the_phantom():
    from rcmskill.figures import scene
    from rcmskill.sim.phantom import Phantom

    rcm = np.array([-0.4, 0.43, 0.25])
    path = rcm + np.linspace(0.0, 1.0, 50)[:, None] * [0.02, 0.0, 0.1]
    fig = scene(phantom=Phantom(rcm), rcm=rcm, paths={"a": path})
    ranges = np.array([fig.layout.scene[f"{a}axis"].range for a in "xyz"])
    lo, hi = path.min(0), path.max(0)
    assert (ranges[:, 0] < lo).all() and (ranges[:, 1] > hi).all()
    pad = 0.15 * (hi - lo).max()  # a margin of the longest side, not the phantom's box
    np.testing.assert_allclose(ranges, np.c_[lo - pad, hi + pad])
    ratio = fig.layout.scene.aspectratio
    np.testing.assert_allclose([ratio.x, ratio.y, ratio.z], (hi - lo + 2 * pad) / 0.1 / 1.3)


@pytest.mark.slow  # the view's first choice: a skill, an optimum, a robot run
def test_a_change_is_drawn_as_the_search_goes_then_judged_by_the_plan_then_run(view):
    """A port not solved before: the optimum's best path so far is drawn after each round of
    its search, the robot's verdict from its plan comes before the executed run's, and a
    newer port cancels an older port's search at its next round."""
    drawn = []
    view._draw_path = lambda path, draw=view._draw_path: drawn.append(path) or draw(path)
    try:
        _drawn_as_it_goes(view, drawn)
    finally:
        del view._draw_path


def _drawn_as_it_goes(view, drawn):
    view.x.value = -0.02  # one change (the slider observes it): a port not solved before
    view.wait()
    t = view.timings
    assert 0 < t["first_s"] <= t["drawn_s"] <= t["verdict_s"] <= t["robot_s"], t
    assert len(drawn) >= 2  # the start and at least the round that checks its neighbours
    np.testing.assert_array_equal(drawn[-1], view.result.path)  # the last drawn is the optimum
    n = view.result.numbers
    assert n["robot_stage"] == "executed" and view.result.plan is not None
    np.testing.assert_array_equal(view.result.plan.q, view.result.robot.q_planned)
    assert "from its run in" in view.status.value
    view.x.value = 0.04  # a newer port, and at once an even newer one
    older, choice = view._thread, view.choice()
    view.y.value = 0.03
    older.join(timeout=10)
    assert not older.is_alive()
    view.wait()
    assert view.result.choice.offset == (0.04, 0.03)
    # the older port's search stopped at its next round: no optimum of it was kept
    cfg = view.explorer.config(choice)
    assert (int(cfg.seed), tuple(cfg.rcm.new)) not in view.explorer._optima


@pytest.mark.slow  # the view's first choice: a skill, an optimum, a robot run
def test_a_newer_choice_cancels_the_older_one_at_its_next_update(view):
    view.learner.value = "pi2"  # the paper's PI2: seconds of learning
    older = view._thread
    time.sleep(0.5)
    view.x.value = 0.01  # a newer choice while it learns
    older.join(timeout=10)
    assert not older.is_alive()  # stopped at its next update, not at its end
    view.wait()
    assert view.result.choice.offset[0] == 0.01 and view.result.choice.learner == "pi2"


@pytest.mark.slow  # the view's first choice: a skill, an optimum, a robot run
def test_rapid_changes_compute_one_at_a_time_and_end_on_the_last(view):
    """Six changes at once (typing, clicking): the older ones stop or never start, no two share
    the cores, and the view ends on the last."""
    view.learner.value = "optimum"
    view.wait()
    active, most, started = [0], [0], []
    compute = view.explorer.compute

    def counting(choice, **kwargs):
        started.append(choice.offset)
        active[0] += 1
        most[0] = max(most[0], active[0])
        try:
            return compute(choice, **kwargs)
        finally:
            active[0] -= 1

    view.explorer.compute = counting
    try:
        for i in range(6):
            view.x.value = round(0.01 * i - 0.03, 3)
        view.wait()
    finally:
        del view.explorer.compute
    assert most[0] == 1
    assert len(started) < 6  # those that waited behind a newer choice never started
    assert view.result.choice.offset[0] == 0.02 and started[-1][0] == 0.02
    assert "from its run in" in view.status.value


@pytest.mark.slow  # the view's first choice: a skill, an optimum, a robot run
def test_an_interrupt_while_waiting_stops_the_views_work(view):
    """Ctrl-C (the kernel's interrupt) while a cell waits for the view: raised in the cell, and
    the work it waited for stops at its next update instead of running on."""
    import _thread
    import threading

    view.learner.value = "pi2"
    view.wait()
    view.budget.value = 20 * view.budget.value  # tens of seconds of learning
    worker = view._thread
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            view.wait()
    finally:
        timer.cancel()
    worker.join(timeout=5)
    assert not worker.is_alive()
    assert view.status.value == "stopped"
    assert view.result.choice.budget != view.budget.value  # the stopped choice left no result


@pytest.mark.slow
def test_the_views_pi2_path_is_the_runners_for_the_same_port(tmp_path, cfg):
    """``python -m rcmskill.run pi2_new_rcm rcm.new=PORT`` learns the path the explore view
    draws for that port with ``pi2`` at its budget."""
    e = Explorer(cfg)
    task = cfg.pi2.new
    choice = Choice((0.03, -0.02), "pi2", int(task.n_updates) * int(task.n_rollouts), 0)
    drawn = e.compute(choice)
    port = "[" + ",".join(repr(float(v)) for v in drawn.port) + "]"
    subprocess.run(
        [
            sys.executable, "-m", "rcmskill.run", "pi2_new_rcm", "profile=quick",
            f"rcm.new={port}", "paths.results=r", "allow_failed_claims=true",
        ],
        check=True, capture_output=True, cwd=tmp_path,
    )  # fmt: skip
    with np.load(tmp_path / "r" / "data" / "pi2_new_rcm.npz") as z:
        np.testing.assert_array_equal(drawn.path, z["final_trajectory"])
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())["pi2_new_rcm"]
    assert drawn.numbers["passage_mm"] == pytest.approx(metrics["rcm_passage_mm"], rel=1e-12)
    # the view's optimum is searched on two threads, the runner's serially: the same passage
    # step, the cost to Clarabel's tolerance
    assert drawn.numbers["cost_over_optimum"] == pytest.approx(
        metrics["cost_over_optimum"], rel=1e-7
    )


def test_any_results_folder_is_drawn_in_3d_and_a_missing_one_is_named(tmp_path, cfg):
    folder = tmp_path / "r"
    (folder / "data").mkdir(parents=True)
    path = np.linspace([-0.44, 0.43, 0.39], list(cfg.goal), 1000)
    np.savez(folder / "data" / "pi2_new_rcm.npz", final_trajectory=path, means=path[None])
    plain = {"rcm": {"original": list(cfg.rcm.original), "new": list(cfg.rcm.new)}}
    (folder / "config.yaml").write_text(yaml.safe_dump({**plain, "goal": list(cfg.goal)}))
    fig = interactive(folder, "pi2_new_rcm")
    by_name = {t.name: t for t in fig.data}
    np.testing.assert_array_equal(np.asarray(by_name["final_trajectory"].z[:-1], float), path[:, 2])
    assert len(by_name["phantom"].x) == 64 and len(by_name["new port"].x) == 1
    with pytest.raises(ValueError, match="run the notebook demonstrations"):
        interactive(folder, "demonstrations")
    with pytest.raises(ValueError, match="no paths to draw"):
        interactive(folder, "gmm_basis")


@pytest.mark.slow  # a kernel, the quick profile's skill, an optimum and a robot run
def test_the_notebook_runs_under_papermill_without_a_browser(tmp_path):
    """09_explore as a batch run: papermill executes it to the end, its view is in the output
    (a widget with the first choice computed), and no cell raised."""
    from pathlib import Path

    notebooks = Path(__file__).resolve().parents[1] / "notebooks"
    out = tmp_path / "09_explore.ipynb"
    subprocess.run(
        [
            sys.executable, "-m", "papermill", str(notebooks / "09_explore.ipynb"), str(out),
            "-y", f"overrides: [profile=quick]\nresults_dir: {tmp_path / 'r'}",
        ],
        check=True, capture_output=True, cwd=notebooks, timeout=300,
    )  # fmt: skip
    cells = json.loads(out.read_text())["cells"]
    outputs = [o for c in cells if c["cell_type"] == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o["output_type"] == "error"]
    views = [o for o in outputs if "application/vnd.jupyter.widget-view+json" in o.get("data", {})]
    assert len(views) == 1  # the explore view (explore.app returns once its first choice is done)
