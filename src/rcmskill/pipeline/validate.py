"""Every check a run makes before it starts, each error naming the key at fault.

:func:`check` validates a whole :class:`~rcmskill.pipeline.config.Config`: every field against
the rule its settings class declares, then what depends on several fields (the DMP's Euler
stability, each learner's settings, the checkpoints of the comparison, the map's budget), the
demonstration files, and the geometry (the ports on the phantom's wall, the goal in its cavity,
every point within the robot's reach). It resolves the keys that may be left to the data:
``goal: null`` (the demonstrations' mean end) and ``rcm.original: null`` (the incision estimated
from them, :func:`rcmskill.demos.estimate_rcm`). The app calls it before the first notebook; a
notebook's setup calls it the same way.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core._settings import check as check_rules
from .config import Config

__all__ = ["check"]


def _fmt(p) -> str:
    return "[" + ", ".join(f"{float(x):.4f}" for x in p) + "]"


def _reach(p: np.ndarray, name: str, reach: float, robot: str) -> None:
    d = float(np.linalg.norm(p))
    if d > reach:
        raise ValueError(
            f"{name}={_fmt(p)} is {d:.3f} m from the robot base, farther than the {robot}'s "
            f"reach of {reach:.3f} m: move it within {reach:.3f} m of the base"
        )


def _groups(cfg: Config) -> None:
    """``demos.kind`` and ``learner.name`` are the groups' options, chosen by the group."""
    from .config import GROUPS

    for group, key in (("demos", "kind"), ("learner", "name")):
        section = getattr(cfg, group)
        value = getattr(section, key)
        chosen = [name for name, cls in GROUPS[group].items() if type(section) is cls]
        if chosen and value != chosen[0]:
            raise ValueError(
                f"{group}.{key}={value!r} does not choose the {group}: choose it with the group, "
                f"{group}=" + "|".join(GROUPS[group]) + f" (this config has {group}={chosen[0]})"
            )


def _learning(cfg: Config, n_steps: int) -> None:
    """What depends on more than one field of the learning sections."""
    from ..core.dmp import DMP
    from ..learning import make

    try:
        DMP.from_settings(cfg.dmp, n_steps)
    except ValueError as e:
        raise ValueError(f"dmp: {str(e).removeprefix('DMP: ')}") from None
    if cfg.dmp.n_basis > n_steps:
        raise ValueError(
            f"dmp.n_basis={cfg.dmp.n_basis} is invalid: it must be at most the "
            f"demonstrations' samples ({n_steps})"
        )
    for name in ("original", "new"):
        try:
            make("pi2", getattr(cfg.pi2, name))
        except ValueError as e:
            raise ValueError(f"pi2.{name}: {e}") from None
        task = getattr(cfg.pi2, name)
        n = int(task.n_updates)
        inside = [int(u) for u in task.snapshots if -n <= int(u) < n]
        if not inside:  # those beyond a short run are dropped; with none, no figure to draw
            raise ValueError(
                f"pi2.{name}.snapshots={list(task.snapshots)} is invalid: none lies within the "
                f"run's updates ({-n} <= u < {n} with pi2.{name}.n_updates={n}; negative counts "
                "from the end)"
            )
    if cfg.learner.name != "pi2":
        try:
            make(cfg.learner.name, cfg.learner)
        except ValueError as e:
            raise ValueError(f"learner ({cfg.learner.name}): {e}") from None
    s = cfg.learners
    for name in s.names:
        if name != "pi2":
            try:
                make(name, getattr(s, name))
            except ValueError as e:
                raise ValueError(f"learners.{name}: {e}") from None
    if not s.first_checkpoint <= s.target_rollouts <= s.budget:
        raise ValueError(
            f"learners: first_checkpoint ({s.first_checkpoint}) <= target_rollouts "
            f"({s.target_rollouts}) <= budget ({s.budget}) does not hold"
        )
    for name in s.names:
        batch = make(name, cfg.pi2.new if name == "pi2" else getattr(s, name)).batch
        if s.budget < batch:
            raise ValueError(
                f"learners.budget={s.budget} is invalid: it must pay for one update of {name} "
                f"({batch} rollouts)"
            )


def _demonstrations(cfg: Config) -> tuple[Config, np.ndarray]:
    """Load (and validate) the demonstrations; resolve ``goal`` and ``rcm.original`` nulls."""
    from .. import demos as demos_mod
    from ..core.geometry import closest_approach

    d = cfg.demos
    if d.kind == "synthetic":
        for key in ("goal", "rcm.original"):
            value = cfg.goal if key == "goal" else cfg.rcm.original
            if value is None:
                raise ValueError(
                    f"{key}=null takes it from your demonstrations (demos=file); the synthetic "
                    f"demonstrator needs {key} set"
                )
        from ..experiments import load_demonstrations

        try:  # the run's own demonstrations (its seed), which the checks below look at
            X = load_demonstrations(cfg)
        except ValueError as e:
            raise ValueError(f"demos: {e}") from None
        return cfg, X
    X = demos_mod.from_settings(d, rcm=None, goal=None, seed=None)
    if cfg.goal is None:
        cfg = dataclasses.replace(cfg, goal=X[:, -1].mean(axis=0).tolist())
    if cfg.rcm.original is None:
        point, _ = demos_mod.estimate_rcm(X)
        cfg = dataclasses.replace(cfg, rcm=dataclasses.replace(cfg.rcm, original=point.tolist()))
    rcm = np.asarray(cfg.rcm.original, dtype=float)
    miss, _ = closest_approach(X, rcm)
    tol = float(d.rcm_tolerance)
    far = np.flatnonzero(miss > tol)
    if len(far):
        estimate, _ = demos_mod.estimate_rcm(X)
        worst = int(far[np.argmax(miss[far])])
        sources = [  # the file (and the demonstration in it) of each, in the loaded order
            source
            for *_, source in demos_mod.load_recordings(
                d.path, rate=float(d.rate), units=d.units, transform=d.transform
            )
        ]
        raise ValueError(
            f"demos: demonstration {worst + 1} of {len(X)} ({sources[worst]}) passes "
            f"{miss[worst] * 1e3:.1f} mm from rcm.original={_fmt(rcm)} ({len(far)} pass "
            f"farther than demos.rcm_tolerance = {tol * 1e3:.1f} mm): set rcm.original where "
            f"your demonstrations pass the incision (they come together near "
            f"{_fmt(estimate)}), or rcm.original=null to use that estimate"
        )
    return cfg, X


def _geometry(cfg: Config, X: np.ndarray) -> None:
    from ..sim.phantom import Phantom
    from ..sim.robot import check_options, reach

    rcm = np.asarray(cfg.rcm.original, dtype=float)
    new = np.asarray(cfg.rcm.new, dtype=float)
    goal = np.asarray(cfg.goal, dtype=float)
    limit = reach(cfg.robot.name)
    points = {"rcm.original": rcm, "rcm.new": new, "goal": goal}
    if cfg.start is not None:
        points["start"] = np.asarray(cfg.start, dtype=float)
    for name, p in points.items():
        _reach(p, name, limit, cfg.robot.name)
    phantom = Phantom(rcm, cfg.phantom)
    phantom.check_port(new, "rcm.new")
    phantom.check_goal(goal, "goal")
    if cfg.start is not None:
        start = points["start"]
        w = phantom.local(start)[2]
        if w <= phantom.wall:
            z = float(phantom.wall_height(start[:2])) + phantom.wall
            raise ValueError(
                f"start={_fmt(start)} lies {'in' if w > -phantom.wall else 'under'} the phantom's "
                f"upper wall: the tool starts above it; at x, y = {start[0]:.4f}, {start[1]:.4f} "
                f"set its z above {z:.4f}"
            )
    check_options(cfg.robot, phantom, n_samples=X.shape[1])
    far = np.linalg.norm(X, axis=2).max()
    if far > limit + cfg.robot.tool_length:
        raise ValueError(
            f"demos: the demonstrations reach {far:.3f} m from the robot base, farther than the "
            f"{cfg.robot.name} with its tool can ({limit + cfg.robot.tool_length:.3f} m): are "
            f"demos.units and demos.transform right?"
        )


def check(cfg: Config) -> Config:
    """Check a whole config before anything runs; returns it with the nulls resolved.

    Raises
    ------
    ValueError
        Naming the key at fault and the value it needs.
    """
    from ..experiments import rcm_map

    _groups(cfg)
    check_rules(cfg)
    estimated = cfg.rcm.original is None
    cfg, X = _demonstrations(cfg)
    _learning(cfg, X.shape[1])
    try:
        _geometry(cfg, X)
    except ValueError as e:
        if not estimated:
            raise
        raise ValueError(
            f"{e}; rcm.original=null placed the incision where your demonstrations come "
            f"together, at {_fmt(cfg.rcm.original)}, and that estimate lies on the insertion "
            "line, often up to about a centimetre above the wall: give rcm.original where the "
            "tool passes the incision, or move the other points as said"
        ) from None
    rcm_map.check(cfg)
    return cfg
