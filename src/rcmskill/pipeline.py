"""What the notebooks compute, from their plain parameters (the composed config's sections).

Each notebook receives plain dictionaries and lists (``seed``, ``rcm``,
``goal``, ``start``, ``demos``, ``dmp``, ``gmm``, ``pi2``, ...) and calls these
functions, so that every notebook computes what it needs itself, the same way
and from the same seed: no state passes between notebooks.

Seeds: ``seed`` feeds one :class:`numpy.random.SeedSequence`, split into one
child per purpose (demonstrations, EM, each PI2 task, Fig. 3's starts), so a
notebook that runs only one of them draws the same numbers as one that runs all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import demos as demos_mod
from . import paper, tasks
from .dmp import DMP
from .pi2 import LearningResult
from .skill import Skill, learn_skill

__all__ = [
    "Learned",
    "check_settings",
    "learn",
    "load_demonstrations",
    "make_dmp",
    "new_rcm",
    "original_rcm",
    "passage",
    "random_starts",
    "robot_run",
    "seeds",
]

_PURPOSES = ("demos", "gmm", "original", "new", "starts", "robot")


def seeds(seed: int) -> dict[str, np.random.Generator]:
    """One generator per purpose, all from ``seed`` (keys: demos, gmm, original, new, ...)."""
    children = np.random.SeedSequence(int(seed)).spawn(len(_PURPOSES))
    return {k: np.random.default_rng(c) for k, c in zip(_PURPOSES, children, strict=True)}


def load_demonstrations(demos: dict, rcm: dict, goal, seed: int) -> np.ndarray:
    """The demonstrations the config names.

    Parameters
    ----------
    demos : dict
        The ``demos`` section: ``kind`` "synthetic" (the demonstrator's settings)
        or "file" (``path``, ``n_samples``).
    rcm : dict
        ``original`` and ``new``, each [x, y, z].
    goal : list of float
    seed : int

    Returns
    -------
    ndarray, shape (n_demos, n_samples, 3)
    """
    kind = demos.get("kind")
    if kind == "file":
        return demos_mod.load(demos["path"], n_samples=int(demos["n_samples"]))
    if kind != "synthetic":
        raise ValueError(f"demos.kind must be 'synthetic' or 'file', got {kind!r}")
    rcm0 = np.asarray(rcm["original"], dtype=float)
    return demos_mod.synthesize(
        int(demos["n_demos"]),
        int(demos["n_samples"]),
        rcm=rcm0,
        goal=np.asarray(goal, dtype=float),
        start_center=rcm0 + np.asarray(demos["start_above_rcm"], dtype=float),
        start_radius=float(demos["start_radius"]),
        duration_range=tuple(demos["duration_range"]),
        passage_range=tuple(demos["passage_range"]),
        tremor_amplitude=float(demos["tremor_amplitude"]),
        tremor_band=tuple(demos["tremor_band"]),
        noise_std=float(demos["noise_std"]),
        hold=tuple(demos["hold"]),
        balanced=bool(demos["balanced"]),
        rate=float(demos["rate"]),
        seed=seeds(seed)["demos"],
    )


def make_dmp(dmp: dict, n_steps: int) -> DMP:
    """The DMP of the ``dmp`` section for movements of ``n_steps`` samples."""
    return DMP(
        int(dmp["n_basis"]),
        int(n_steps),
        alpha_s=float(dmp["alpha_s"]),
        k_p=float(dmp["k_p"]),
        k_v=None if dmp.get("k_v") is None else float(dmp["k_v"]),
        dt=float(dmp["dt"]),
        width=float(dmp["width"]),
        scaling=str(dmp["scaling"]),
        scale_floor=float(dmp["scale_floor"]),
    )


@dataclass(frozen=True)
class Learned:
    """The demonstrations, the skill learned from them, and the start the tasks use."""

    demos: np.ndarray
    skill: Skill
    start: np.ndarray
    goal: np.ndarray


def learn(
    demos: dict, dmp: dict, gmm: dict, rcm: dict, goal, start, seed: int, position: bool = False
) -> Learned:
    """Demonstrations to skill (sec. III.A-C), from the config's sections.

    ``start`` null means the skill's own start, the demonstrations' mean start;
    ``position`` also fits the position GMM of eq. (2) (Fig. 3).
    """
    X = load_demonstrations(demos, rcm, goal, seed)
    goal = np.asarray(goal, dtype=float)
    skill = learn_skill(
        X,
        make_dmp(dmp, X.shape[1]),
        goal=goal,
        n_components=int(gmm["n_components"]),
        tol=float(gmm["tol"]),
        max_iter=int(gmm["max_iter"]),
        reg_covar=float(gmm["reg_covar"]),
        covariance=str(gmm["covariance"]),
        init=str(gmm["init"]),
        position=position,
        seed=seeds(seed)["gmm"],
    )
    x0 = skill.start if start is None else np.asarray(start, dtype=float)
    return Learned(X, skill, x0, goal)


def random_starts(demos: np.ndarray, n: int, seed: int) -> np.ndarray:
    """Fig. 3's starts: uniform in the box the demonstrations start in, shape (n, 3)."""
    lo, hi = demos[:, 0].min(axis=0), demos[:, 0].max(axis=0)
    return seeds(seed)["starts"].uniform(lo, hi, size=(int(n), demos.shape[2]))


def passage(paths: np.ndarray, point, goal, prefix: str = "") -> dict[str, float]:
    """Closest approach to ``point`` and end error to ``goal``, in mm (max over paths).

    Parameters
    ----------
    paths : ndarray, shape (..., n_steps, 3)
    point, goal : array_like, shape (3,)
    prefix : str
        Prepended to the keys ``rcm_passage_mm`` and ``goal_error_mm``.
    """
    from .geometry import closest_approach

    d, _ = closest_approach(paths, np.asarray(point, dtype=float))
    e = np.linalg.norm(np.asarray(paths)[..., -1, :] - np.asarray(goal, dtype=float), axis=-1)
    return {
        f"{prefix}rcm_passage_mm": 1e3 * float(np.max(d)),
        f"{prefix}goal_error_mm": 1e3 * float(np.max(e)),
    }


def _common(pi2: dict, robot: dict, task: dict, seed: np.random.Generator) -> dict:
    """Keyword arguments both tasks take: the shared PI2 section and the task's own."""
    return {
        "eta1": float(pi2["eta1"]),
        "eta2": float(pi2["eta2"]),
        "sample_time": float(pi2["sample_time"]),
        "reach": float(robot["reach"]),
        "n_rollouts": int(task["n_rollouts"]),
        "lam": float(task["lam"]),
        "control_weight": float(pi2["control_weight"]),
        "n_reuse": int(pi2["n_reuse"]),
        "terminal_weight": float(task["terminal_weight"]),
        "n_updates": int(task["n_updates"]),
        "snapshots": tuple(int(u) for u in task["snapshots"]),
        "noise": float(task["noise"]),
        "noise_decay": float(task["noise_decay"]),
        "learn_goal": bool(task["learn_goal"]),
        "goal_noise": float(task["goal_noise"]),
        "seed": seed,
    }


def original_rcm(learned: Learned, pi2: dict, rcm: dict, robot: dict, seed: int) -> LearningResult:
    """Fig. 6's run (:func:`rcmskill.tasks.original_rcm`) from the config's sections."""
    task = pi2["original"]
    return tasks.original_rcm(
        learned.skill,
        x0=learned.start,
        goal=learned.goal,
        rcm=np.asarray(rcm["original"], dtype=float),
        disturbance=float(task["disturbance"]),
        goal_disturbance=float(task["goal_disturbance"]),
        **_common(pi2, robot, task, seeds(seed)["original"]),
    )


def new_rcm(
    learned: Learned, pi2: dict, rcm: dict, robot: dict, seed: int, rcm_cost: str | None = None
) -> LearningResult:
    """Figs. 7-9's run (:func:`rcmskill.tasks.new_rcm`) from the config's sections."""
    task = pi2["new"]
    return tasks.new_rcm(
        learned.skill,
        x0=learned.start,
        goal=learned.goal,
        rcm_new=np.asarray(rcm["new"], dtype=float),
        eta3=float(pi2["eta3"]),
        rcm_cost=str(task["rcm_cost"] if rcm_cost is None else rcm_cost),
        line=str(task["line"]),
        **_common(pi2, robot, task, seeds(seed)["new"]),
    )


def robot_run(learned: Learned, pi2: dict, rcm: dict, robot: dict, seed: int):
    """Figs. 10-11: learn the new-RCM path (as :func:`new_rcm`) and execute it on the arm.

    Returns
    -------
    learning : LearningResult
        The new-RCM run whose final mean path the arm follows.
    run : rcmskill.robot.RobotRun
        What the simulation recorded.
    """
    from . import robot as arm  # PyBullet only where the robot is needed

    learning = new_rcm(learned, pi2, rcm, robot, seed)
    run = arm.run(
        learning.trajectory,
        np.asarray(rcm["new"], dtype=float),
        robot=str(robot["name"]),
        tool_length=float(robot["tool_length"]),
        tool_diameter=float(robot["tool_diameter"]),
        rate=float(robot["rate"]),
        substeps=int(robot["substeps"]),
    )
    return learning, run


def _check_robot(section: dict, n_samples: int) -> None:
    from . import robot as arm

    try:
        arm.check_options(
            robot=section["name"],
            tool_length=float(section["tool_length"]),
            tool_diameter=float(section["tool_diameter"]),
            rate=float(section["rate"]),
            substeps=section["substeps"],
        )
    except ValueError as e:
        # the messages start with the option's name; the config calls ``robot`` ``name``
        message = str(e)
        message = "name" + message[5:] if message.startswith("robot ") else message
        raise ValueError(f"robot.{message}") from None
    if not 2 <= int(section["frames"]) <= n_samples:
        raise ValueError(
            f"robot.frames must be in [2, {n_samples}] (one GIF frame per chosen sample of the "
            f"path), got {section['frames']}"
        )
    if not float(section["fps"]) > 0:
        raise ValueError(f"robot.fps must be > 0, got {section['fps']}")
    image = list(section["image"])
    if len(image) != 2 or min(image) < 8:
        raise ValueError(f"robot.image must be [width, height], each >= 8 pixels, got {image}")


def check_settings(cfg: dict) -> None:
    """Refuse bad values before anything runs, naming the setting.

    Checks the points against the robot's reach, builds the DMP and the PI2
    cost (which validate their own settings), and loads and validates any
    demonstration files.

    Parameters
    ----------
    cfg : dict
        The whole composed config as plain containers.
    """
    reach = float(cfg["robot"]["reach"])
    tasks.check_reach(cfg["rcm"]["original"], "rcm.original", reach)
    tasks.check_reach(cfg["rcm"]["new"], "rcm.new", reach)
    tasks.check_reach(cfg["goal"], "goal", reach)
    if cfg.get("start") is not None:
        tasks.check_reach(cfg["start"], "start", reach)
    if int(cfg["reproduction"]["n"]) < 1:
        raise ValueError(f"reproduction.n must be >= 1, got {cfg['reproduction']['n']}")
    if not float(cfg["reproduction"]["k_p"]) > 0:
        raise ValueError(f"reproduction.k_p must be > 0, got {cfg['reproduction']['k_p']}")
    n_samples = int(cfg["demos"]["n_samples"])
    make_dmp(cfg["dmp"], n_samples)
    p = cfg["pi2"]
    for name in ("original", "new"):
        try:
            tasks.make_cost(
                paper.default_start(),
                np.asarray(cfg["goal"]),
                eta1=p["eta1"],
                eta2=p["eta2"],
                eta3=p["eta3"] if name == "new" else 0.0,
                rcm=np.asarray(cfg["rcm"]["new"]),
                rcm_cost=p["new"]["rcm_cost"],
                line=p["new"]["line"] if name == "new" else "start_goal",
                terminal_weight=p[name]["terminal_weight"],
                sample_time=p["sample_time"],
            )
        except ValueError as e:
            raise ValueError(f"pi2.{name}: {e}") from None
    from .pi2 import PI2

    for name in ("original", "new"):
        task = p[name]
        try:
            PI2(
                make_dmp(cfg["dmp"], n_samples),
                None,
                np.zeros(3),
                n_rollouts=task["n_rollouts"],
                noise=task["noise"],
                noise_decay=task["noise_decay"],
                goal_noise=task["goal_noise"],
                lam=task["lam"],
                control_weight=p["control_weight"],
                n_reuse=p["n_reuse"],
            )
        except ValueError as e:
            raise ValueError(f"pi2.{name}: {e}") from None
        if int(task["n_updates"]) < 1:
            raise ValueError(f"pi2.{name}.n_updates must be >= 1, got {task['n_updates']}")
    _check_robot(cfg["robot"], n_samples)
    if cfg["demos"]["kind"] == "file":
        demos_mod.load(cfg["demos"]["path"], n_samples=n_samples)
