"""``python -m rcmskill.assemble_map DIR [--out OUT]``: Fig. 13 from a sweep of ports.

A map too large for one machine runs as one job per port, each the experiment ``rcm_port``
(:mod:`rcmskill.experiments.rcm_port`, the port in ``rcm.new``), through the kernel-free
runner and any Hydra launcher::

    python -m rcmskill.run rcm_port -m 'rcm.new=[x1,y1,z1],[x2,y2,z2]' hydra/launcher=joblib
    python -m rcmskill.run rcm_port -m 'rcm.new=...' hydra/launcher=submitit_slurm

Every job writes ``data/rcm_port.npz`` into its results folder. This command finds them all
under ``DIR`` (the sweep's folder), checks that the jobs ran one config (every section but
``rcm.new`` and how to run), arranges their ports on the grid they span (x fastest, as
:func:`rcmskill.experiments.rcm_map.grid_ports` orders them) and writes the same results as the
notebook ``rcm_map``: ``data/rcm_map.npz``, Fig. 13, the metrics and the claim, and the config
(the jobs' with ``rcm_map.grid`` and ``rcm_map.extent`` set to the grid they span, and ``rcm.new``
the paper's P_RCM_new, which the figure marks). A port whose job failed (``FAILED.json``, e.g.
a port the phantom refuses) or left no results is in the map as not feasible, with the reason.

``OUT`` defaults to ``DIR/rcm_map``. The exit status is 3 when the claim is missed (the results
are written), 1 when the folder holds no port or the jobs disagree.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np
import yaml

__all__ = ["assemble", "main"]

#: Keys that say how a job ran, not what it computed (they may differ between jobs).
_RUN_KEYS = ("notebooks", "jobs", "paths", "log_level", "allow_failed_claims")
_PORT = re.compile(r"^rcm\.new=\[([^\]]*)\]$")


def _failed_ports(folder: Path) -> list[tuple[np.ndarray, str]]:
    """Ports of failed jobs (``FAILED.json``): their ``rcm.new`` override and the error."""
    out = []
    for marker in sorted(folder.rglob("FAILED.json")):
        entry = json.loads(marker.read_text())
        for override in entry.get("overrides", []):
            m = _PORT.match(override.replace(" ", ""))
            if m:
                port = np.array([float(v) for v in m.group(1).split(",")])
                out.append((port, f"job failed: {entry.get('error')}"))
    return out


def _differences(a: dict, b: dict, prefix: str = "") -> list[str]:
    keys = []
    for k in sorted(set(a) | set(b)):
        name = f"{prefix}{k}"
        if name in ("rcm.new", *_RUN_KEYS):
            continue
        x, y = a.get(k), b.get(k)
        if isinstance(x, dict) and isinstance(y, dict):
            keys += _differences(x, y, f"{name}.")
        elif x != y:
            keys.append(name)
    return keys


def assemble(folder: str | Path):
    """The map of the ``rcm_port`` jobs under ``folder``.

    Returns
    -------
    cfg : rcmskill.pipeline.config.Config
        The jobs' config, ``rcm_map.grid`` and ``rcm_map.extent`` set to the grid the ports
        span, ``rcm.new`` the paper's P_RCM_new, ``notebooks`` ``[rcm_map]``.
    computed : dict
        As :func:`rcmskill.experiments.rcm_map.map_ports` returns it: ``ports``, ``results``,
        ``goal``, ``wall_s`` (None: the jobs ran apart).

    Raises
    ------
    ValueError
        When ``folder`` holds no ``data/rcm_port.npz``, the jobs ran different configs (the
        keys named), or two jobs computed the same port.
    """
    import dataclasses

    from ..core.paper import P_RCM_NEW
    from ..experiments.rcm_map import empty_port, grid_ports, port_layout, unstack_ports
    from ..pipeline.config import from_plain

    folder = Path(folder)
    files = sorted(folder.rglob("data/rcm_port.npz"))
    if not files:
        raise ValueError(
            f"{folder} holds no data/rcm_port.npz: run the ports first (python -m rcmskill.run "
            "rcm_port -m 'rcm.new=[x1,y1,z1],[x2,y2,z2]' hydra/launcher=joblib)"
        )
    plains, results, goal = [], [], None
    for path in files:
        config = path.parent.parent / "config.yaml"
        if not config.exists():
            raise ValueError(f"{path} has no config.yaml beside its data folder")
        plains.append(yaml.safe_load(config.read_text()))
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        results += unstack_ports(data)
        goal = data["goal"] if goal is None else goal
    first = plains[0]
    for path, plain in zip(files[1:], plains[1:], strict=True):
        keys = _differences(first, plain)
        if keys:
            raise ValueError(
                f"the jobs ran different configs: {files[0]} and {path} differ in "
                f"{', '.join(keys)}; assemble one sweep at a time"
            )
    sections = {k: v for k, v in first.items() if k not in _RUN_KEYS}
    cfg = from_plain(sections)
    origin = np.asarray(cfg.rcm.original, dtype=float)
    ports = np.array([r["port"] for r in results])
    seen = {}
    for path, p in zip(files, ports, strict=True):  # one port per job
        key = tuple(np.round(p, 9))
        if key in seen:
            raise ValueError(f"port {p.tolist()} is in both {seen[key]} and {path}")
        seen[key] = path
    failed = _failed_ports(folder)
    known = ports if not failed else np.vstack([ports, [p for p, _ in failed]])
    x_mm, y_mm = port_layout(known, origin)
    extent = [float(np.round(np.max(np.abs(v)) * 1e-3, 9)) for v in (x_mm, y_mm)]
    cfg = dataclasses.replace(
        cfg,
        rcm=dataclasses.replace(cfg.rcm, new=list(P_RCM_NEW)),
        rcm_map=dataclasses.replace(cfg.rcm_map, grid=[len(x_mm), len(y_mm)], extent=extent),
        notebooks=["rcm_map"],
    )
    # every port of the grid the ports span, x fastest: a result where a job made one
    dx, dy = np.meshgrid(x_mm, y_mm)
    xy = origin[:2] + 1e-3 * np.column_stack([dx.ravel(), dy.ravel()])
    index = {tuple(k): i for i, k in enumerate(np.round((ports[:, :2] - origin[:2]) * 1e3, 3))}
    grid_results = []
    n_steps = results[0]["path"].shape[0]
    for cell, (x, y) in zip(np.column_stack([dx.ravel(), dy.ravel()]), xy, strict=True):
        i = index.get(tuple(cell))
        if i is not None:
            grid_results.append(results[i])
            continue
        reasons = [r for p, r in failed if np.allclose(p[:2], (x, y), atol=1e-9)]
        port = next((p for p, _ in failed if np.allclose(p[:2], (x, y), atol=1e-9)), None)
        if port is None:
            from ..experiments._common import phantom_of

            port = phantom_of(cfg).on_wall(np.array([x, y]))
        r = empty_port(port, n_steps)
        r["reason"] = reasons[0] if reasons else f"no result under {folder}"
        grid_results.append(r)
    regular = np.allclose(grid_ports(cfg)[:, :2], xy, atol=1e-9)
    if not regular:
        print(
            "rcmskill.assemble_map: the ports are not evenly spaced around rcm.original; "
            "config.yaml's rcm_map.grid and rcm_map.extent describe only their bounding grid",
            file=sys.stderr,
        )
    computed = {
        "ports": np.array([r["port"] for r in grid_results]),
        "results": grid_results,
        "goal": np.asarray(goal, dtype=float),
        "wall_s": None,
    }
    return cfg, computed


def main(argv: list[str] | None = None) -> int:
    """Assemble, save, report; returns the exit status."""
    from ..experiments import rcm_map
    from ..pipeline import results

    parser = argparse.ArgumentParser(
        prog="python -m rcmskill.assemble_map",
        description="Fig. 13 and data/rcm_map.npz from the rcm_port jobs of a sweep.",
    )
    parser.add_argument("dir", type=Path, help="the sweep's folder (searched recursively)")
    parser.add_argument("--out", type=Path, default=None, help="results folder (DIR/rcm_map)")
    args = parser.parse_args(argv)
    try:
        cfg, computed = assemble(args.dir)
    except ValueError as e:
        print(f"rcmskill.assemble_map: {e}", file=sys.stderr)
        return 1
    outcome = rcm_map.outcome(cfg, computed)
    out = args.out if args.out is not None else args.dir / "rcm_map"
    results.save(out, outcome, config=cfg)
    m = outcome.metrics
    print(
        f"{m['n_transferred']} of {m['n_ports']} ports transfer ({m['n_feasible']} feasible); "
        f"results in {out}"
    )
    missed = outcome.failed_claims
    for name in missed:
        c = outcome.claims[name]
        print(
            f"rcmskill.assemble_map: MISSED {name}: {c['metric']} = {c['value']} (needs "
            f"{c['op']} {c['threshold']:g})",
            file=sys.stderr,
        )
    return 3 if missed else 0
