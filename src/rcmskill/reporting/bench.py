"""Benchmark: medians of repeated runs, ours against the peers measured in the same run.

Run ``python -m rcmskill.bench [--json PATH] [--repeats N] [--only GROUP ...]``. It prints a
table and optionally writes a JSON list of rows
``{"name", "what", "ours_s", "peer", "peer_s", "target", "met"}`` (``peer`` and ``peer_s``
are null where there is no peer; ``target`` is the speed target of the row, if it has one, and
``met`` whether this run met it). BLAS runs single-threaded for every measurement, ours and the
peers', so that the numbers do not depend on what the other core is doing. This is a script,
not a test: it asserts nothing, and a missed target is printed as MISSED.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from .. import demos
from ..core.dmp import DMP
from ..core.gmr import GMR, fit_gmm
from ..core.paper import GOAL, P_RCM_NEW
from ..core.skill import SkillSettings, learn_skill
from ..learning import tasks
from ..learning.pi2 import PI2

GOAL, RCM_NEW = np.asarray(GOAL), np.asarray(P_RCM_NEW)


def _dmp(n_basis: int = 30, n_steps: int = 1000) -> DMP:
    return DMP(n_basis, n_steps)


def _row(
    name: str,
    what: str,
    ours_s: float,
    peer: str | None = None,
    peer_s=None,
    *,
    max_s: float | None = None,
    max_ratio: float | None = None,
) -> dict:
    """A row of the table: ours in seconds, the peer measured in the same run (if any), and the
    row's target, at most ``max_s`` seconds or at most ``max_ratio`` times the peer."""
    row = {
        "name": name,
        "what": what,
        "ours_s": float(ours_s),
        "peer": peer,
        "peer_s": None if peer_s is None else float(peer_s),
        "target": None,
        "met": None,
    }
    if max_s is not None:
        row["target"], row["met"] = f"<= {max_s:g} s", bool(ours_s <= max_s)
    elif max_ratio is not None:
        row["target"], row["met"] = f"<= {max_ratio:g} x peer", bool(ours_s <= max_ratio * peer_s)
    return row


def _timed(fn: Callable[[], object], n: int) -> float:
    """Median seconds of ``n`` single calls of ``fn`` (for calls of a second or more)."""
    times = []
    for _ in range(n):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def median_time(fn: Callable[[], object], repeats: int, min_time: float = 0.02) -> float:
    """Median seconds of one call of ``fn`` over ``repeats`` timings (each >= ``min_time``)."""
    fn()  # warm-up
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    number = max(1, int(min_time / once))
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - start) / number)
    return float(np.median(times))


def _dmp_rows(repeats: int) -> list[dict]:
    from movement_primitives.dmp import DMP as PeerDMP

    rows = []
    rng = np.random.default_rng(0)
    for label, n_roll, n_steps in (
        ("", 10, 1000),
        ("_10x_steps", 10, 10000),
        ("_10x_rollouts", 100, 1000),
    ):
        dmp = _dmp(30, n_steps)
        omega = rng.normal(size=(n_roll, 3, 30))
        goal, x0 = GOAL, GOAL + np.array([0.0, 0.0, 0.23])
        ours = median_time(lambda: dmp.rollout(omega, goal, x0), repeats)  # noqa: B023
        peer = PeerDMP(
            n_dims=3,
            execution_time=1.0,
            dt=1.0 / (n_steps - 1),
            n_weights_per_dim=30,
            int_dt=1.0 / (n_steps - 1),
        )
        peer.configure(start_y=x0, goal_y=goal)
        weights = rng.normal(size=(n_roll, 90))

        def peers(peer=peer, weights=weights):
            for w in weights:  # the peer rolls out one DMP per call
                peer.set_weights(w)
                peer.open_loop()

        peer_s = median_time(peers, max(3, repeats // 3))
        rows.append(
            {
                "name": f"dmp_rollouts{label}",
                "what": f"{n_roll} rollouts x {n_steps} steps, 3-D",
                "ours_s": ours,
                "peer": "movement_primitives DMP.open_loop",
                "peer_s": peer_s,
            }
        )
    return rows


def _gmr_rows(repeats: int) -> list[dict]:
    from gmr import GMM

    rng = np.random.default_rng(1)
    K, d = 10, 4
    means = rng.normal(size=(K, d))
    A = rng.normal(size=(K, d, d))
    cov = A @ A.transpose(0, 2, 1) + 0.1 * np.eye(d)
    priors = rng.dirichlet(np.ones(K))
    ours, peer = GMR(priors, means, cov, [0]), GMM(K, priors, means, cov)
    x = rng.normal(size=(1000, 1))
    idx = np.array([0])
    rows = [
        {
            "name": "gmr_predict",
            "what": "1000 queries, K = 10, 4-D",
            "ours_s": median_time(lambda: ours.predict(x, covariance="exact"), repeats),
            "peer": "gmr GMM.predict",
            "peer_s": median_time(lambda: peer.predict(idx, x), repeats),
        }
    ]
    X = demos.synthesize(seed=0)
    dmp = _dmp()
    F = dmp.forcing_targets(X, np.broadcast_to(GOAL, (7, 3)))
    data = np.hstack([np.tile(np.arange(1000.0), 7)[:, None], F.reshape(-1, 3)])
    g = SkillSettings()
    em = {"tol": g.tol, "max_iter": g.max_iter, "reg_covar": g.reg_covar, "init": "kmeans"}

    def peer_fit():
        GMM(K, random_state=np.random.RandomState(0)).from_samples(data, n_iter=100)

    rows.append(
        {
            "name": "gmm_fit",
            "what": "EM, K = 10, 7 x 1000 samples of (t, F)",
            "ours_s": median_time(lambda: fit_gmm(data, K, seed=0, **em), max(3, repeats // 3)),
            "peer": "gmr GMM.from_samples",
            "peer_s": median_time(peer_fit, 3),
        }
    )
    return rows


def _pi2_rows(repeats: int, skill) -> list[dict]:
    from dataclasses import replace

    rows = []
    new = tasks.new_problem(skill)
    original = tasks.original_problem(skill, rng=0)
    for label, K, n_steps, base, task in (
        ("", 10, 1000, original, "original-RCM"),
        ("_10x_steps", 10, 10000, original, "original-RCM"),
        ("_10x_rollouts", 100, 1000, original, "original-RCM"),
        ("_new_rcm", 10, 1000, new, "new-RCM"),
        ("_new_rcm_k40", 40, 1000, new, "new-RCM"),
    ):
        problem = base
        if n_steps != base.dmp.n_steps:
            dmp = _dmp(30, n_steps)
            problem = replace(base, dmp=dmp, _cache={})
        learner = PI2(n_rollouts=K, lam=10.0, noise_decay=1.0, n_reuse=0).bind(problem)
        omega, goal = problem.split(problem.theta0)
        rng, a = np.random.default_rng(2), problem.scale
        what = f"one update of Algorithm 1, K = {K}, {n_steps} steps, 3-D, the {task} cost"
        ours = median_time(
            lambda: learner.update(omega, goal, 0.02, 0.0, a, rng, with_mean=False),  # noqa: B023
            repeats,
        )
        rows.append(_row(f"pi2_update{label}", what, ours))

    def learning():
        tasks.learn(new, rng=0)

    what = "a whole new-RCM run (paper settings: K = 40, 600 updates)"
    rows.append(_row("pi2_learning", what, median_time(learning, 3, min_time=0.0)))
    return rows


def _robot_rows(repeats: int, skill) -> list[dict]:
    from ..sim import robot
    from ..sim.phantom import Phantom
    from ..sim.robot.model import pybullet as p

    path = tasks.learn(tasks.new_problem(skill), rng=0).trajectory
    phantom = Phantom()
    s = robot.RobotSettings()
    n = max(3, repeats // 5)
    runs = [robot.run(path, RCM_NEW, phantom=phantom, settings=s) for _ in range(n)]
    ours = float(np.median([r.wall_time for r in runs]))

    def bare() -> float:
        """The same scene, start pose and physics steps; no commands, no contact queries."""
        with robot.bullet() as c:
            model = robot.load_robot(
                c, s.name, tool_length=s.tool_length, tool_diameter=s.tool_diameter
            )
            scene = robot.build_scene(c, phantom, RCM_NEW, cutaway=False)
            p.setCollisionFilterPair(model.body, scene["table"], -1, -1, 0, physicsClientId=c)
            p.setPhysicsEngineParameter(
                fixedTimeStep=1.0 / (s.rate * s.substeps),
                numSolverIterations=s.solver_iterations,
                physicsClientId=c,
            )
            model.set_q(runs[0].q_planned[0])  # the arm holds there, the tool above the port
            start = time.perf_counter()
            for _ in range(len(path) * s.substeps):
                p.stepSimulation(physicsClientId=c)
            return time.perf_counter() - start

    simulated = len(path) / s.rate
    return [
        {
            "name": "robot_execution",
            "what": f"the learned puncture on the LWR4+, {simulated:.0f} s simulated "
            f"({len(path)} samples at {s.rate:.0f} Hz, {s.substeps} physics steps each); "
            "real-time factor = simulated / these",
            "ours_s": ours,
            "peer": "PyBullet stepSimulation alone, same scene, start pose and steps",
            "peer_s": float(np.median([bare() for _ in range(n)])),
        }
    ]


#: The optimum's targets (s), per task.
OPTIMUM_TARGETS = {"new_rcm": 1.0, "original_rcm": 0.2}


def _optimum_rows(repeats: int) -> list[dict]:
    """The optimum of each task against the cvxpy formulation it replaced, on the skills of
    seeds 0, 1 and 2: medians of the times, and how far the two optima are apart."""
    from ..learning import _optimum_cvxpy, optimum

    n = max(1, repeats // 5)
    skills = [learn_skill(demos.synthesize(seed=s), goal=GOAL, seed=s) for s in (0, 1, 2)]
    rows = []
    for task, target in OPTIMUM_TARGETS.items():
        ours, peer, agree, two, agree2 = [], [], [], [], []
        threaded = task == "new_rcm"  # the explore view's task: also on two threads
        for seed, skill in enumerate(skills):
            problem = (
                tasks.new_problem(skill)
                if task == "new_rcm"
                else tasks.original_problem(skill, rng=0)
            )
            found = {}

            def fast(p=problem, found=found):
                found["fast"] = optimum.solve(p)

            def reference(p=problem, found=found):
                found["reference"] = _optimum_cvxpy.solve(p)

            def threads(p=problem, found=found):
                found["threads"] = optimum.solve(p, workers=2)

            if seed == 0:  # the times: seed 0's task, median of n
                ours.append(_timed(fast, n))
                peer.append(_timed(reference, n))
                if threaded:
                    two.append(_timed(threads, n))
            else:
                fast(), reference()
                if threaded:
                    threads()
            a, b = found["fast"], found["reference"]
            agree.append((abs(a.cost - b.cost) / abs(b.cost), a.passage_step == b.passage_step))
            if threaded:
                c = found["threads"]
                rel = abs(c.cost - a.cost) / abs(a.cost)
                agree2.append((rel, c.passage_step == a.passage_step))
        worst = max(d for d, _ in agree)
        same_step = all(same for _, same in agree)
        what = (
            f"rcmskill.solve_optimum, the {task} task (Clarabel's API); against the cvxpy "
            f"formulation on the skills of seeds 0-2: |J - J_ref| / J_ref <= {worst:.1e}, "
            f"the same passage step: {'yes' if same_step else 'NO'}"
        )
        rows.append(
            _row(
                f"optimum_{task}",
                what,
                ours[0],
                "the cvxpy formulation it replaced (learning._optimum_cvxpy), same problem",
                peer[0],
                max_s=target,
            )
        )
        if two:
            worst = max(d for d, _ in agree2)
            same_step = all(same for _, same in agree2)
            rows.append(
                _row(
                    f"optimum_{task}_two_threads",
                    f"the same on two threads (workers=2, the explore view's; the saved results "
                    f"are the serial search's): against the serial on seeds 0-2 |J - J_1| / J_1 "
                    f"<= {worst:.1e}, the same passage step: {'yes' if same_step else 'NO'}",
                    two[0],
                    "the serial search (workers=1), same problem",
                    ours[0],
                    max_s=target,
                )
            )
    return rows


def _learner_rows(repeats: int, skill) -> list[dict]:
    """Each learner's run of 5,000 rollouts on the new-RCM task."""
    from dataclasses import replace

    from ..experiments.learners import run_learner
    from ..pipeline.config import Config

    problem = tasks.new_problem(skill)
    rows = []
    n = max(1, repeats // 5)
    cfg = Config()
    cfg = replace(cfg, learners=replace(cfg.learners, budget=5000))
    for name in cfg.learners.names:
        seeds = iter(range(1000, 1000 + n))  # learner seeds 1000, 1001, ...: one per run

        def run(name=name, seeds=seeds):
            run_learner(cfg, name, problem, "new_rcm", next(seeds))

        what = f"{name} on the new-RCM task, 5,000 rollouts"
        rows.append(_row(f"learner_{name}", what, _timed(run, n)))
    return rows


_FLOOR = """
import sys, time
from pathlib import Path
from rcmskill.pipeline.kernels import NotebookRunner
folder = Path(sys.argv[1])
jobs = [(p.stem, p, folder / ("out-" + p.name), {}) for p in sorted(folder.glob("*.ipynb"))]
NotebookRunner(int(sys.argv[2]), lambda s: None, quiet=True).run(jobs)
"""


#: What the import floor's notebooks run: the libraries the paper notebooks use, nothing else.
_IMPORTS = (
    "import numpy, scipy, sklearn, matplotlib.pyplot, pybullet\n"
    "from rcmskill import experiments\n"
    "from rcmskill.pipeline import notebook, results"
)


def _floor_notebooks(folder, source: str, stems) -> None:
    """One notebook per stem whose only cell (the ``parameters`` cell) runs ``source``."""
    import nbformat

    folder.mkdir()
    for stem in stems:
        nb = nbformat.v4.new_notebook()
        nb.metadata["kernelspec"] = {
            "name": "python3",
            "display_name": "Python 3",
            "language": "python",
        }
        cell = nbformat.v4.new_code_cell(source)
        cell.metadata["tags"] = ["parameters"]
        nb.cells = [cell]
        nbformat.write(nb, folder / f"{stem}.ipynb")


def _app(*args: str, cwd) -> None:
    import subprocess
    import sys

    subprocess.run(
        [sys.executable, "-m", "rcmskill.reproduce", *args, "allow_failed_claims=true"],
        check=True,
        capture_output=True,
        cwd=cwd,
    )


def _reproduce_rows(jobs: int = 2, repeats: int = 3) -> list[dict]:
    """The six paper notebooks by the app against two floors run the same way: six empty
    notebooks, and six that only import the libraries; medians of ``repeats`` runs each."""
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    from ..experiments import NOTEBOOKS

    six = list(NOTEBOOKS)[:6]  # Figs. 2-11
    times = {"empty": [], "imports": [], "ours": []}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        _floor_notebooks(tmp / "empty", "x = 1", [NOTEBOOKS[n] for n in six])
        _floor_notebooks(tmp / "imports", _IMPORTS, [NOTEBOOKS[n] for n in six])
        for i in range(repeats):
            for floor in ("empty", "imports"):
                t0 = time.perf_counter()
                subprocess.run(
                    [sys.executable, "-c", _FLOOR, str(tmp / floor), str(jobs)],
                    check=True,
                    capture_output=True,
                )
                times[floor].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            notebooks = "notebooks=[" + ",".join(six) + "]"
            _app(f"paths.results={tmp}/r{i}", notebooks, f"jobs={jobs}", cwd=tmp)
            times["ours"].append(time.perf_counter() - t0)
    ours = float(np.median(times["ours"]))
    what = (
        f"python -m rcmskill.reproduce, the six paper notebooks (Figs. 2-11), jobs={jobs}, "
        f"wall time of the command, median of {repeats}"
    )
    return [
        _row(
            "reproduce",
            what,
            ours,
            "floor: six empty notebooks, the same runner (one process, jobs at a time)",
            float(np.median(times["empty"])),
        ),
        _row(
            "reproduce_vs_imports",
            what,
            ours,
            "six notebooks that only import numpy, scipy, scikit-learn, matplotlib, "
            "pybullet and rcmskill, the same runner",
            float(np.median(times["imports"])),
            max_ratio=1.3,
        ),
    ]


#: The explore view's target (s): one change of the port, with the optimum.
EXPLORE_TARGET = 2.0


def _explore_rows(grid: int = 3) -> list[dict]:
    """The explore view's computation of one port change, as the view makes it (the optimum of
    a port not seen before on two threads, the robot's plan, then its run), over a ``grid`` x
    ``grid`` of ports over ``rcm_map.extent`` (the skill learned first, as the view does once)."""
    import dataclasses

    from ..experiments.explore import Choice, Explorer
    from ..pipeline.config import compose
    from ..pipeline.validate import check

    cfg = check(compose([]))
    cfg = dataclasses.replace(cfg, rcm_map=dataclasses.replace(cfg.rcm_map, grid=[grid, grid]))
    explorer = Explorer(cfg)
    explorer.skill(int(cfg.seed))
    (ex, ey) = cfg.rcm_map.extent
    times = {"first": [], "drawn": [], "verdict": [], "robot": []}
    for dx in np.linspace(-ex, ex, grid):
        for dy in np.linspace(-ey, ey, grid):
            first = []
            t0 = time.perf_counter()
            result = explorer.compute(
                Choice((float(dx), float(dy))),
                searching=lambda *_, first=first, t0=t0: first.append(time.perf_counter() - t0),
            )
            times["drawn"].append(time.perf_counter() - t0)
            times["first"].append(first[0] if first else times["drawn"][-1])
            explorer.plan(result)
            times["verdict"].append(time.perf_counter() - t0)
            explorer.execute(result)
            times["robot"].append(time.perf_counter() - t0)

    def over(name) -> str:
        t = times[name]
        return f"median {np.median(t):.2f} s; {sum(x > EXPLORE_TARGET for x in t)} of {len(t)} over"

    return [
        _row(
            "explore_change_first",
            f"09_explore, one change of the port with the optimum: its search's first path "
            f"drawn, the largest over {grid * grid} ports of rcm_map.extent ({over('first')} "
            f"{EXPLORE_TARGET:g} s)",
            max(times["first"]),
        ),
        _row(
            "explore_change",
            f"the same, the optimum's path and numbers drawn ({over('drawn')} the target)",
            max(times["drawn"]),
            max_s=EXPLORE_TARGET,
        ),
        _row(
            "explore_change_verdict",
            f"the same, until the robot's verdict from its plan: reach, joint limits, contact "
            f"({over('verdict')} the target)",
            max(times["verdict"]),
            max_s=EXPLORE_TARGET,
        ),
        _row(
            "explore_change_robot",
            f"the same, until the executed run's verdict and tracking ({over('robot')} the target)",
            max(times["robot"]),
            max_s=EXPLORE_TARGET,
        ),
    ]


#: The whole reproduction's targets (s): the command, and the notebooks that set its length.
REPRODUCE_ALL_TARGETS = {"all": 120.0, "learners": 60.0, "rcm_map": 60.0}


def _reproduce_all_rows(jobs: int = 2, repeats: int = 1) -> list[dict]:
    """``python -m rcmskill.reproduce`` as a user runs it (eight notebooks, the paper profile),
    and each notebook's wall time within it (``provenance.json``); medians of ``repeats``."""
    import json
    import tempfile
    from pathlib import Path

    from ..experiments import NOTEBOOKS

    total, per = [], {name: [] for name in NOTEBOOKS}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            t0 = time.perf_counter()
            _app(f"paths.results={tmp}/r{i}", f"jobs={jobs}", cwd=tmp)
            total.append(time.perf_counter() - t0)
            prov = json.loads((Path(tmp) / f"r{i}" / "provenance.json").read_text())
            for name, entry in prov["notebooks"].items():
                per[name].append(entry["wall_s"])
    what = (
        f"python -m rcmskill.reproduce, all eight notebooks, paper profile, jobs={jobs} on "
        f"this machine's cores, wall time of the command, median of {repeats}"
    )
    target = REPRODUCE_ALL_TARGETS["all"]
    rows = [_row("reproduce_all", what, float(np.median(total)), max_s=target)]
    for name, values in per.items():
        rows.append(
            _row(
                f"reproduce_all_{name}",
                f"notebook {NOTEBOOKS[name]}'s wall time within reproduce_all (sharing the "
                "cores with the notebook beside it)",
                float(np.median(values)),
                max_s=REPRODUCE_ALL_TARGETS.get(name),
            )
        )
    return rows


#: The test suite's targets (s): the everyday loop and the whole suite.
TEST_TARGETS = {"not slow": 60.0, "all": 180.0}


def _test_rows() -> list[dict]:
    """The README's test command and the everyday loop, timed once each (from a checkout)."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    if not (root / "tests").is_dir() or not (root / "pyproject.toml").exists():
        print("bench: no tests/ beside the package (not a checkout): the tests group is skipped")
        return []
    rows = []
    for label, marker in (("tests_fast", ["-m", "not slow"]), ("tests_all", [])):
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *marker],
            cwd=root,
            capture_output=True,
            text=True,
        )
        took = time.perf_counter() - t0
        tail = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else ""
        what = f"python -m pytest {' '.join(marker)}".strip() + f" (exit {proc.returncode}: {tail})"
        rows.append(_row(label, what, took, max_s=TEST_TARGETS["not slow" if marker else "all"]))
    return rows


def run(repeats: int = 15, only: tuple[str, ...] = ()) -> list[dict]:
    """Measure every row (or the groups ``only``: dmp, gmr, pi2, robot, optimum, explore,
    learners, reproduce, reproduce_all, tests)."""
    with threadpool_limits(limits=1, user_api="blas"):
        skill = learn_skill(demos.synthesize(seed=0), goal=GOAL, seed=0)
        groups = {
            "dmp": lambda: _dmp_rows(repeats),
            "gmr": lambda: _gmr_rows(repeats),
            "pi2": lambda: _pi2_rows(repeats, skill),
            "robot": lambda: _robot_rows(repeats, skill),
            "optimum": lambda: _optimum_rows(repeats),
            "explore": _explore_rows,
            "learners": lambda: _learner_rows(repeats, skill),
            "reproduce": _reproduce_rows,
            "reproduce_all": lambda: _reproduce_all_rows(repeats=max(1, repeats // 5)),
            "tests": _test_rows,
        }
        unknown = set(only) - set(groups)
        if unknown:
            raise ValueError(f"unknown groups {sorted(unknown)}; known: {', '.join(groups)}")
        rows = []
        for name, make in groups.items():
            if not only or name in only:
                rows += make()
        return [{"target": None, "met": None, **r} for r in rows]


def format_table(rows: list[dict]) -> str:  # noqa: D103
    """The rows as a text table with the ratio peer / ours."""
    lines = [
        f"{'name':<30} {'ours (ms)':>11} {'peer (ms)':>11} {'peer/ours':>10} {'target':>16}  "
        "what; peer"
    ]
    for r in rows:
        peer = "" if r["peer_s"] is None else f"{1e3 * r['peer_s']:11.3f}"
        ratio = "" if r["peer_s"] is None else f"{r['peer_s'] / r['ours_s']:10.2f}"
        target = ""
        if r.get("target"):
            target = f"{r['target']} {'met' if r['met'] else 'MISSED'}"
        lines.append(
            f"{r['name']:<30} {1e3 * r['ours_s']:11.3f} {peer:>11} {ratio:>10} {target:>16}  "
            f"{r['what']}; {r['peer'] or '-'}"
        )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m rcmskill.bench", description=__doc__)
    parser.add_argument(
        "--json",
        help="write the rows to this JSON file (with --only: replace those groups' rows in it)",
    )
    parser.add_argument("--repeats", type=int, default=15, help="timings per row (median)")
    parser.add_argument(
        "--only",
        nargs="*",
        default=(),
        help="groups: dmp gmr pi2 robot optimum explore learners reproduce reproduce_all tests",
    )
    args = parser.parse_args(argv)
    rows = run(args.repeats, tuple(args.only))
    print(format_table(rows))
    if args.json:
        path = Path(args.json)
        if args.only and path.exists():  # the other groups' rows stay as they were measured
            rows = merge_rows(json.loads(path.read_text()), rows)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps(rows, indent=2))
        tmp.replace(path)  # all or nothing: an interrupted write leaves the old file


def merge_rows(old: list[dict], new: list[dict]) -> list[dict]:
    """``old`` with the rows of ``new`` in place of those of the same name (in ``old``'s order),
    and each other row of ``new`` next to its group: after the row that precedes it in ``new``,
    else before the first row of ``new`` after it that ``old`` has, else at the end."""
    by_name = {r["name"]: r for r in new}
    out = [by_name.get(r["name"], r) for r in old]
    names = [r["name"] for r in out]
    for i, r in enumerate(new):
        if r["name"] in names:
            continue
        before = [x["name"] for x in new[:i] if x["name"] in names]
        after = [x["name"] for x in new[i + 1 :] if x["name"] in names]
        if before:
            at = names.index(before[-1]) + 1
        elif after:
            at = names.index(after[0])
        else:
            at = len(out)
        out.insert(at, r)
        names.insert(at, r["name"])
    return out
