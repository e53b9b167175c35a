"""Benchmark: medians of repeated runs, ours against the peers measured in the same run.

Run ``python -m rcmskill.bench [--json PATH] [--repeats N]``. It prints a table
and optionally writes a JSON list of rows
``{"name", "what", "ours_s", "peer", "peer_s"}`` (``peer`` and ``peer_s`` are
null where there is no peer). BLAS runs single-threaded for every
measurement, ours and the peers', so that the numbers do not depend on what
the other core is doing. This is a script, not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from . import demos, paper, tasks
from .dmp import DMP
from .gmr import GMR, fit_gmm
from .pi2 import PI2
from .skill import learn_skill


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
        dmp = DMP(30, n_steps=n_steps)
        omega = rng.normal(size=(n_roll, 3, 30))
        goal, x0 = paper.default_goal(), paper.default_start()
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
            "ours_s": median_time(lambda: ours.predict(x), repeats),
            "peer": "gmr GMM.predict",
            "peer_s": median_time(lambda: peer.predict(idx, x), repeats),
        }
    ]
    X = demos.synthesize(seed=0)
    dmp = DMP()
    F = dmp.forcing_targets(X, np.broadcast_to(paper.default_goal(), (7, 3)))
    data = np.hstack([np.tile(np.arange(1000.0), 7)[:, None], F.reshape(-1, 3)])

    def peer_fit():
        GMM(K, random_state=np.random.RandomState(0)).from_samples(data, n_iter=100)

    rows.append(
        {
            "name": "gmm_fit",
            "what": "EM, K = 10, 7 x 1000 samples of (t, F)",
            "ours_s": median_time(lambda: fit_gmm(data, K, seed=0), max(3, repeats // 3)),
            "peer": "gmr GMM.from_samples",
            "peer_s": median_time(peer_fit, 3),
        }
    )
    return rows


def _pi2_rows(repeats: int, skill) -> list[dict]:
    rows = []
    x0, goal = skill.start, paper.default_goal()
    # the original-RCM task's cost (d_X to the start-goal line, acceleration, terminal) and
    # the new-RCM task's (d_X to the line broken at the port, the via point, terminal)
    original = tasks.make_cost(x0, goal)
    new = tasks.make_cost(
        x0, goal, eta3=paper.ETA[2], rcm=paper.P_RCM_NEW, line="via_rcm", terminal_weight=1e10
    )
    for label, K, n_steps, cost, task in (
        ("", 10, 1000, original, "original-RCM"),
        ("_10x_steps", 10, 10000, original, "original-RCM"),
        ("_10x_rollouts", 100, 1000, original, "original-RCM"),
        ("_new_rcm", 10, 1000, new, "new-RCM"),
        ("_new_rcm_k40", 40, 1000, new, "new-RCM"),
    ):
        dmp = DMP(30, n_steps=n_steps)
        omega = skill.omega  # shape only matters for timing
        learner = PI2(dmp, cost, x0, n_rollouts=K, noise=0.02)
        rng, a = np.random.default_rng(2), np.ones(3)
        rows.append(
            {
                "name": f"pi2_update{label}",
                "what": f"one update of Algorithm 1, K = {K}, {n_steps} steps, 3-D, "
                f"the {task} cost",
                "ours_s": median_time(
                    lambda: learner.update(omega, goal, 0.02, 0.0, a, rng, with_mean=False),  # noqa: B023
                    repeats,
                ),
                "peer": None,
                "peer_s": None,
            }
        )

    def learning():
        tasks.new_rcm(skill, x0=skill.start, goal=paper.default_goal(), seed=0)

    rows.append(
        {
            "name": "pi2_learning",
            "what": "a whole new_rcm run (paper settings: K = 40, 600 updates)",
            "ours_s": median_time(learning, 3, min_time=0.0),
            "peer": None,
            "peer_s": None,
        }
    )
    return rows


def _robot_rows(repeats: int, skill) -> list[dict]:
    import pybullet as p

    from . import robot

    path = tasks.new_rcm(skill, x0=skill.start, goal=paper.default_goal(), seed=0).trajectory
    rate, substeps = 50.0, 20
    n = max(3, repeats // 5)
    runs = [robot.run(path, paper.P_RCM_NEW, rate=rate, substeps=substeps) for _ in range(n)]
    ours = float(np.median([r.wall_time for r in runs]))

    def bare() -> float:
        """The same scene, start pose and physics steps; no commands, no contact queries."""
        with robot.bullet() as c:
            model = robot.load_robot(c, "lwr4plus", tool_length=0.25, tool_diameter=0.006)
            scene = robot.build_scene(c, paper.P_RCM_NEW, path[-1])
            p.setCollisionFilterPair(model.body, scene["table"], -1, -1, 0, physicsClientId=c)
            p.setPhysicsEngineParameter(
                fixedTimeStep=1.0 / (rate * substeps), numSolverIterations=10, physicsClientId=c
            )
            model.set_q(runs[0].q_planned[0])  # the arm holds there, the tool above the port
            start = time.perf_counter()
            for _ in range(len(path) * substeps):
                p.stepSimulation(physicsClientId=c)
            return time.perf_counter() - start

    simulated = len(path) / rate
    return [
        {
            "name": "robot_execution",
            "what": f"the learned puncture on the LWR4+, {simulated:.0f} s simulated "
            f"({len(path)} samples at {rate:.0f} Hz, {substeps} physics steps each); "
            "real-time factor = simulated / these",
            "ours_s": ours,
            "peer": "PyBullet stepSimulation alone, same scene, start pose and steps",
            "peer_s": float(np.median([bare() for _ in range(n)])),
        }
    ]


def run(repeats: int = 15) -> list[dict]:
    """Measure every row; returns the rows."""
    with threadpool_limits(limits=1, user_api="blas"):
        skill = learn_skill(demos.synthesize(seed=0), DMP(), goal=paper.default_goal())
        rows = _dmp_rows(repeats) + _gmr_rows(repeats) + _pi2_rows(repeats, skill)
        return rows + _robot_rows(repeats, skill)


def format_table(rows: list[dict]) -> str:
    """The rows as a text table with the ratio peer / ours."""
    lines = [f"{'name':<26} {'ours (ms)':>11} {'peer (ms)':>11} {'peer/ours':>10}  what; peer"]
    for r in rows:
        peer = "" if r["peer_s"] is None else f"{1e3 * r['peer_s']:11.3f}"
        ratio = "" if r["peer_s"] is None else f"{r['peer_s'] / r['ours_s']:10.1f}"
        lines.append(
            f"{r['name']:<26} {1e3 * r['ours_s']:11.3f} {peer:>11} {ratio:>10}  "
            f"{r['what']}; {r['peer'] or '-'}"
        )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m rcmskill.bench", description=__doc__)
    parser.add_argument("--json", help="write the rows to this JSON file")
    parser.add_argument("--repeats", type=int, default=15, help="timings per row (median)")
    args = parser.parse_args(argv)
    rows = run(args.repeats)
    print(format_table(rows))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
