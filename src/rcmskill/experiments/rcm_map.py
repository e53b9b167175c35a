"""Fig. 13 (beyond the paper): where does the skill transfer? New ports across the upper wall.

Every port of a grid around ``rcm.original`` on the phantom's upper wall is a new-RCM task
(Figs. 7-9's, with that port as P_RCM_new): it is learned by ``rcm_map.learner``, compared with
the optimum of its own cost, and executed on the robot (Figs. 10-11's run, the port as the RCM).
Each port is computed on its own, from the config and the port alone (its learner seed is drawn
from ``seed`` and the port's coordinates), so a port's numbers do not depend on the grid around
it, and a map too large for one machine is the same map when its ports run as separate jobs
(:func:`rcm_port`, assembled by ``python -m rcmskill.assemble_map``).

A port *transfers* when the learned path passes it and ends at the goal within
``claims.passage_mm`` and ``claims.goal_mm``, and the robot executes it within
``claims.tip_rms_mm`` (tip RMS) and ``claims.shaft_rcm_mm`` (the shaft's largest distance from
the port while inserted) with nothing but the shaft touching the phantom or the table. A port
the phantom refuses, or whose path the robot cannot execute (its inverse kinematics finds no
posture, or the path misses the port by more than ``robot.port_tolerance``), is not feasible:
its robot metrics are NaN, and it is reported, not raised.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..core._settings import Rule, integer, setting
from ..core._settings import check as check_rules
from ..core.geometry import closest_approach
from ..learning import LearnerName, make
from ._common import (
    SKILL_SECTIONS,
    Learned,
    Outcome,
    learn,
    new_rcm_problem,
    parallel,
    phantom_of,
)
from ._optimum import solve_optimum
from .claims import Claim
from .learners import run_learner

__all__ = [
    "PORT_KEYS",
    "SECTIONS",
    "VERDICTS",
    "MapSettings",
    "check",
    "empty_port",
    "grid_ports",
    "map_figure",
    "map_ports",
    "outcome",
    "port_layout",
    "port_seed",
    "run",
    "run_port",
    "stack_ports",
    "transfers",
    "unstack_ports",
]

#: The config sections this experiment reads.
SECTIONS = (*SKILL_SECTIONS, "pi2", "learners", "rcm_map", "robot", "phantom")


def _pair(rule: Rule, need: str) -> Rule:
    return Rule(lambda v: len(v) == 2 and all(rule.holds(x) for x in v), need)


@dataclass
class MapSettings:
    """Where the skill transfers (Fig. 13), the ``rcm_map`` section's defaults.

    A port transfers when the claims' thresholds hold for it (passage, goal, tip RMS, shaft-RCM,
    no contact but the shaft's, joints within their limits).

    Attributes
    ----------
    grid : [int, int]
        Ports along x and y, on the phantom's upper wall around ``rcm.original``.
    extent : [float, float]
        Half-widths of the grid in x and y, m.
    learner : LearnerName
        The learner of each port (``pi2`` with ``pi2.new``'s settings, or one of ``learners``
        with its settings there).
    budget : int
        Exploration rollouts per port.
    optimum : bool
        Compare each port's cost with the optimum of its own cost.
    n_jobs : int
        Ports computed at once (joblib).
    """

    grid: list[int] = setting(
        factory=lambda: [7, 7], rule=_pair(integer(1, 1000), "[nx, ny], two integers in [1, 1000]")
    )
    extent: list[float] = setting(
        factory=lambda: [0.10, 0.10],
        rule=_pair(
            Rule(lambda e: float(e) >= 0 and float(e) <= 2.0, ""),
            "[x, y], two half-widths in [0, 2] m",
        ),
    )
    learner: LearnerName = LearnerName.pi2_cma
    budget: int = setting(5000, rule=integer(1, 10_000_000))
    optimum: bool = True
    n_jobs: int = setting(2, rule=integer(1, 1024))


#: A port's verdict, by code (the index): what Fig. 13's last panel shows.
VERDICTS = (
    "transfers",
    "learned and executed, misses a threshold",
    "the robot cannot execute it",
    "not on the phantom's wall",
)
#: A port's numbers (each a float, NaN where not measured), in the order of the arrays.
PORT_KEYS = (
    "passage_mm",
    "goal_mm",
    "cost",
    "optimum",
    "cost_ratio",
    "tip_rms_mm",
    "tip_max_mm",
    "shaft_rcm_mm",
    "joint_margin_deg",
    "contacts",
    "shaft_contacts",
    "torque_ratio",
)
#: What each key of :data:`PORT_KEYS` is read from in :meth:`rcmskill.sim.robot.RobotRun.metrics`.
_ROBOT_KEYS = {
    "tip_rms_mm": "tip_rms_mm",
    "tip_max_mm": "tip_max_mm",
    "shaft_rcm_mm": "shaft_rcm_max_mm",
    "joint_margin_deg": "joint_margin_deg",
    "contacts": "contacts",
    "shaft_contacts": "shaft_contacts",
    "torque_ratio": "torque_ratio",
}
#: Per-port wall times (s), kept out of the arrays and metrics.
_TIMES = ("learn_s", "optimum_s", "robot_s")


# -- settings and ports ---------------------------------------------------------------------------
def check(cfg) -> None:
    """Refuse bad ``rcm_map`` settings before anything runs, naming the key.

    Raises
    ------
    ValueError
        A field that breaks its rule (:class:`MapSettings`), ``rcm_map.extent`` 0 along an
        axis with more than one port, or ``rcm_map.budget`` below one update of
        ``rcm_map.learner`` (or that learner's settings, ``learners.<name>``, invalid).
    """
    s = check_rules(cfg.rcm_map, "rcm_map.")
    for axis, n, e in zip("xy", s.grid, s.extent, strict=True):
        if n > 1 and e == 0:
            raise ValueError(
                f"rcm_map.extent is 0 in {axis} but rcm_map.grid puts {n} ports along it: they "
                f"would coincide; give rcm_map.extent a {axis} half-width > 0 or set its grid to 1"
            )
    name = s.learner
    settings = cfg.pi2.new if name == "pi2" else getattr(cfg.learners, name)
    try:
        batch = make(name, settings).batch
    except (TypeError, ValueError) as e:
        raise ValueError(f"learners.{name} (rcm_map.learner): {e}") from None
    if s.budget < batch:
        raise ValueError(
            f"rcm_map.budget must be an integer of at least one update of {name} "
            f"({batch} rollouts), got {s.budget!r}"
        )


def _offsets(n: int, half: float) -> np.ndarray:
    """``n`` offsets evenly over ``[-half, half]`` (0 for one), rounded to the nanometre so that
    a port shared by two grids has the same coordinates in both."""
    if n == 1:
        return np.zeros(1)
    return np.round(np.linspace(-half, half, n), 9)


def grid_ports(cfg) -> np.ndarray:
    """The ports of the map: ``rcm_map.grid`` over ``rcm_map.extent`` around ``rcm.original``,
    on the upper wall's mid-plane (:meth:`rcmskill.sim.phantom.Phantom.wall_height`).

    Returns
    -------
    ndarray, shape (ny * nx, 3)
        x varies fastest: port ``j * nx + i`` is at the ``i``-th x and ``j``-th y offset.
    """
    (nx, ny), (ex, ey) = cfg.rcm_map.grid, cfg.rcm_map.extent
    origin = np.asarray(cfg.rcm.original, dtype=float)
    dx, dy = np.meshgrid(_offsets(int(nx), float(ex)), _offsets(int(ny), float(ey)))
    xy = origin[:2] + np.column_stack([dx.ravel(), dy.ravel()])
    return phantom_of(cfg).on_wall(xy)


def port_seed(cfg, port) -> int:
    """The learner seed of ``port``: drawn from ``seed`` and the port's x and y in micrometres.

    Stable: the same config and port give the same seed whatever grid the port is part of.
    """
    um = [int(round(float(v) * 1e6)) % 2**32 for v in np.asarray(port, dtype=float)[:2]]
    return int(np.random.SeedSequence([int(cfg.seed), *um]).generate_state(1)[0])


def transfers(metrics: dict, claims) -> np.ndarray:
    """Where the skill transfers: every threshold of ``claims`` met (NaN fails).

    Parameters
    ----------
    metrics : dict of str to array_like, shape (G,)
        ``passage_mm``, ``goal_mm``, ``tip_rms_mm``, ``shaft_rcm_mm``, ``contacts``,
        ``joint_margin_deg`` (the joints must stay within their limits, as the robot run's
        claim says).
    claims : rcmskill.experiments.claims.ClaimsSettings

    Returns
    -------
    ndarray of bool, shape (G,)
    """
    m = {
        k: np.asarray(metrics[k], dtype=float)
        for k in (
            "passage_mm",
            "goal_mm",
            "tip_rms_mm",
            "shaft_rcm_mm",
            "contacts",
            "joint_margin_deg",
        )
    }
    with np.errstate(invalid="ignore"):
        return (
            (m["passage_mm"] <= claims.passage_mm)
            & (m["goal_mm"] <= claims.goal_mm)
            & (m["tip_rms_mm"] <= claims.tip_rms_mm)
            & (m["shaft_rcm_mm"] <= claims.shaft_rcm_mm)
            & (m["contacts"] == 0)
            & (m["joint_margin_deg"] > 0)
        )


# -- one port -------------------------------------------------------------------------------------
def empty_port(port, n_steps: int) -> dict:
    return {
        "port": np.asarray(port, dtype=float),
        "path": np.full((n_steps, 3), np.nan),
        **{k: float("nan") for k in PORT_KEYS},
        "optimum_passage_step": -1,
        "on_wall": False,
        "feasible": False,
        "reason": "",
        "times": dict.fromkeys(_TIMES, float("nan")),
    }


def run_port(cfg, learned: Learned, port, cache=None) -> dict:
    """One port: learn its task, compare with its optimum, execute it on the robot.

    The task is Figs. 7-9's with ``port`` as P_RCM_new
    (:func:`rcmskill.learning.tasks.new_problem`), learned by ``rcm_map.learner`` with
    ``rcm_map.budget`` rollouts from the initial exploration ``pi2.new.noise``
    (:func:`rcmskill.experiments.learners.run_learner`; PI2 with
    ``pi2.new``'s settings, the others with ``learners.<name>``'s), seeded by
    :func:`port_seed`. With ``rcm_map.optimum`` its cost is compared with the optimum
    of that port's cost (:func:`rcmskill.experiments.solve_optimum`, the full search over the
    passage step). The learned mean path is then executed with the port as the RCM
    (:func:`rcmskill.sim.robot.run`).

    Parameters
    ----------
    cfg : rcmskill.pipeline.config.Config
    learned : Learned
    port : array_like, shape (3,)
    cache : path, optional
        The run's cache folder (the optimum of each port is kept there).

    Returns
    -------
    dict
        ``port`` (3,), ``path`` (n_steps, 3) (NaN where not learned), the numbers of
        :data:`PORT_KEYS` (NaN where not measured), ``optimum_passage_step`` (-1: none),
        ``on_wall``, ``feasible`` (on the wall and executed by the robot), ``reason`` (why
        not, '' if feasible) and ``times`` (s: ``learn_s``, ``optimum_s``, ``robot_s``).
    """
    from ..sim import robot  # PyBullet only where the robot is needed

    port = np.asarray(port, dtype=float)
    out = empty_port(port, learned.skill.dmp.n_steps)
    phantom = phantom_of(cfg)
    try:
        phantom.check_port(port, "rcm.new")
    except ValueError as e:
        out["reason"] = str(e)
        return out
    out["on_wall"] = True
    problem = new_rcm_problem(cfg, learned, port=port)
    t0 = time.perf_counter()
    budget = dataclasses.replace(cfg.learners, budget=int(cfg.rcm_map.budget))
    result = run_learner(
        dataclasses.replace(cfg, learners=budget),
        cfg.rcm_map.learner,
        problem,
        "new_rcm",
        port_seed(cfg, port),
    )
    out["times"]["learn_s"] = time.perf_counter() - t0
    path = result.trajectory
    out["path"] = path
    out["passage_mm"] = 1e3 * float(closest_approach(path, port)[0])
    out["goal_mm"] = 1e3 * float(np.linalg.norm(path[-1] - learned.goal))
    out["cost"] = float(result.final_cost)
    if cfg.rcm_map.optimum:
        at_port = dataclasses.replace(cfg, rcm=dataclasses.replace(cfg.rcm, new=port.tolist()))
        opt = solve_optimum(at_port, "new_rcm", problem, cache)
        out["optimum"] = float(opt["cost"])
        out["cost_ratio"] = out["cost"] / out["optimum"]
        out["optimum_passage_step"] = int(opt["passage_step"])
        out["times"]["optimum_s"] = float(opt["solve_s"])
    t0 = time.perf_counter()
    try:
        arm = robot.run(path, port, phantom=phantom, settings=cfg.robot)
    except ValueError as e:  # no posture reaches the path, or the path misses the port
        out["reason"] = f"robot: {e}"
    else:
        m = arm.metrics()
        out.update({k: float(m[src]) for k, src in _ROBOT_KEYS.items()})
        out["feasible"] = True
    out["times"]["robot_s"] = time.perf_counter() - t0
    return out


# -- the arrays of ports ---------------------------------------------------------------------------
def stack_ports(results: list[dict]) -> dict[str, np.ndarray]:
    """Per-port results as the arrays of ``data/rcm_map.npz`` (G = len(results))."""
    return {
        "ports": np.array([r["port"] for r in results], dtype=float).reshape(-1, 3),
        "paths": np.array([r["path"] for r in results], dtype=np.float32),
        **{k: np.array([r[k] for r in results], dtype=float) for k in PORT_KEYS},
        "optimum_passage_step": np.array([r["optimum_passage_step"] for r in results], dtype=int),
        "on_wall": np.array([r["on_wall"] for r in results], dtype=bool),
        "feasible": np.array([r["feasible"] for r in results], dtype=bool),
        "reason": np.array([r["reason"] for r in results], dtype=str),
    }


def unstack_ports(data) -> list[dict]:
    """The per-port results of arrays written by :func:`stack_ports` (``times``: NaN)."""
    out = []
    for i in range(len(data["ports"])):
        r = {
            "port": np.asarray(data["ports"][i], dtype=float),
            "path": np.asarray(data["paths"][i], dtype=float),
            **{k: float(data[k][i]) for k in PORT_KEYS},
            "optimum_passage_step": int(data["optimum_passage_step"][i]),
            "on_wall": bool(data["on_wall"][i]),
            "feasible": bool(data["feasible"][i]),
            "reason": str(data["reason"][i]),
            "times": dict.fromkeys(_TIMES, float("nan")),
        }
        out.append(r)
    return out


def port_layout(ports: np.ndarray, origin) -> tuple[np.ndarray, np.ndarray]:
    """The grid's x and y offsets from ``origin`` (mm, to the micrometre), sorted."""
    d = np.round((np.asarray(ports)[:, :2] - np.asarray(origin, dtype=float)[:2]) * 1e3, 3)
    return np.unique(d[:, 0]), np.unique(d[:, 1])


def map_ports(cfg, learned: Learned, cache=None, progress=None) -> dict:
    """Every port of the grid (:func:`grid_ports`) by :func:`run_port`, ``rcm_map.n_jobs`` at
    a time (joblib).

    Returns
    -------
    dict
        ``ports`` (G, 3), ``results`` (a :func:`run_port` dict per port, in the order of
        ``ports``), ``goal`` (3,), ``wall_s`` (the map's run time, s).
    """
    from joblib import delayed

    check(cfg)
    t0 = time.perf_counter()
    ports = grid_ports(cfg)
    results = [None] * len(ports)
    cache = None if cache is None else str(cache)
    for i, value in parallel(int(cfg.rcm_map.n_jobs))(
        delayed(_indexed)(i, cfg, learned, p, cache) for i, p in enumerate(ports)
    ):
        results[i] = value
        if progress is not None:
            progress(sum(r is not None for r in results), len(ports))
    return {
        "ports": ports,
        "results": results,
        "goal": np.asarray(learned.goal, dtype=float),
        "wall_s": time.perf_counter() - t0,
    }


def _indexed(i, cfg, learned, port, cache):
    return i, run_port(cfg, learned, port, cache)


# -- the outcomes ---------------------------------------------------------------------------------
def _verdicts(data: dict, transferred: np.ndarray) -> np.ndarray:
    return np.select([transferred, data["feasible"], data["on_wall"]], [0, 1, 2], default=3).astype(
        int
    )


def _distance_mm(points: np.ndarray, origin) -> np.ndarray:
    return 1e3 * np.linalg.norm(np.asarray(points) - np.asarray(origin, dtype=float), axis=-1)


def map_figure(data: dict, claims, title: str = ""):
    """Fig. 13 from the arrays of ``data/rcm_map.npz`` and the ``claims`` thresholds."""
    from ..figures import rcm_map as figure

    x_mm, y_mm = data["x_mm"], data["y_mm"]
    n = len(data["ports"])
    maps = {
        k: np.asarray(v).reshape(len(y_mm), len(x_mm))
        for k, v in data.items()
        if np.shape(v) == (n,)
    }
    origin = np.asarray(data["rcm_original"], dtype=float)
    return figure(
        x_mm,
        y_mm,
        {
            k: maps[k]
            for k in ("passage_mm", "goal_mm", "cost_ratio", "joint_margin_deg", "shaft_rcm_mm")
        },
        maps["verdict"],
        maps["contacts"],
        maps["transferred"],
        VERDICTS,
        new_rcm_mm=1e3 * (np.asarray(data["rcm_new"])[:2] - origin[:2]),
        thresholds={
            "passage_mm": claims.passage_mm,
            "goal_mm": claims.goal_mm,
            "shaft_rcm_mm": claims.shaft_rcm_mm,
        },
        title=title,
    )


def outcome(cfg, computed: dict) -> Outcome:
    """Fig. 13, ``data/rcm_map.npz``, the map's metrics and its claim.

    Parameters
    ----------
    cfg : rcmskill.pipeline.config.Config
        ``claims`` (the thresholds of a transfer), ``rcm`` (``original``, the grid's centre;
        ``new``, the paper's P_RCM_new, marked), ``rcm_map`` (named in the title).
    computed : dict
        :func:`map_ports`'s: ``ports`` (G, 3) on a grid, x fastest; ``results``; ``goal``;
        ``wall_s`` (None where unknown).
    """
    ports = np.asarray(computed["ports"], dtype=float)
    origin = np.asarray(cfg.rcm.original, dtype=float)
    paper_port = np.asarray(cfg.rcm.new, dtype=float)
    x_mm, y_mm = port_layout(ports, origin)
    shape = (len(y_mm), len(x_mm))
    if shape[0] * shape[1] != len(ports):
        raise ValueError(f"the {len(ports)} ports do not form a grid of {shape[1]} x {shape[0]}")
    data = stack_ports(computed["results"])
    ok = transfers(data, cfg.claims)
    verdict = _verdicts(data, ok)
    distance = _distance_mm(ports, origin)
    data.update(
        goal=np.asarray(computed["goal"], dtype=float),
        rcm_original=origin,
        rcm_new=paper_port,
        grid=np.array([len(x_mm), len(y_mm)], dtype=int),
        x_mm=x_mm,
        y_mm=y_mm,
        distance_mm=distance,
        transferred=ok,
        verdict=verdict,
    )
    at_origin = distance < 1e-3
    on_grid = np.flatnonzero(_distance_mm(ports, paper_port) < 1e-3)
    learned_ports = data["on_wall"]
    metrics = {
        "learner": cfg.rcm_map.learner,
        "budget": int(cfg.rcm_map.budget),
        "n_ports": len(ports),
        "n_on_wall": int(learned_ports.sum()),
        "n_feasible": int(data["feasible"].sum()),
        "n_transferred": int(ok.sum()),
        "share_transferred": float(ok.mean()),
        "farthest_transferred_mm": float(distance[ok].max()) if ok.any() else None,
        "n_transferred_elsewhere": int((ok & ~at_origin).sum()),
        "rcm_new_distance_mm": float(_distance_mm(paper_port, origin)),
        "rcm_new_on_grid": bool(on_grid.size),
        "passage_mm_worst": float(np.nanmax(data["passage_mm"])) if learned_ports.any() else None,
        "cost_ratio_median": (
            float(np.nanmedian(data["cost_ratio"]))
            if np.isfinite(data["cost_ratio"]).any()
            else None
        ),
        "n_missed_threshold": int((verdict == 1).sum()),
        "n_robot_infeasible": int((verdict == 2).sum()),
        "n_off_wall": int((verdict == 3).sum()),
    }
    if at_origin.any():
        metrics["rcm_original_transfers"] = bool(ok[at_origin][0])
    if on_grid.size:
        metrics["rcm_new_transfers"] = bool(ok[on_grid[0]])
        claims = [
            Claim(
                "rcm_new_transfers",
                "the paper's P_RCM_new, a port of the map, transfers: "
                "passage, goal, tip RMS and shaft-RCM within the claims, no contact but the "
                "shaft's",
                "rcm_new_transfers",
                "==",
                1,
            ),
        ]
    else:
        claims = [
            Claim(
                "transfers_as_far_as_the_paper",
                "the skill transfers to a port at least as "
                "far from rcm.original as the paper's P_RCM_new (passage, goal, tip RMS and "
                "shaft-RCM within the claims, no contact but the shaft's)",
                "farthest_transferred_mm",
                ">=",
                round(metrics["rcm_new_distance_mm"], 3),
            ),
        ]
    fig = map_figure(
        data, cfg.claims, f"{cfg.rcm_map.learner}, {cfg.rcm_map.budget} rollouts per port"
    )
    times = [r["times"] for r in computed["results"] if r["on_wall"]]
    timings = {}
    if computed.get("wall_s") is not None:
        timings["run_s"] = float(computed["wall_s"])
    for k in _TIMES:
        values = [t[k] for t in times if np.isfinite(t[k])]
        if values:
            timings[f"{k[:-2]}_s_per_port"] = float(np.median(values))
            timings[f"{k[:-2]}_s_total"] = float(np.sum(values))
    out = Outcome(
        "rcm_map", figures={"fig13_rcm_map": fig}, data=data, metrics=metrics, timings=timings
    )
    return out.check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``rcm_map`` (Fig. 13) in one call; ``progress(done, total)`` after each port."""
    check(cfg)
    learned = learn(cfg, cache)
    return outcome(cfg, map_ports(cfg, learned, cache, progress))
