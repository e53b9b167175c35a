"""One port of Fig. 13's map, ``rcm.new``: a job of a sweep (no notebook).

``python -m rcmskill.run rcm_port -m rcm.new=[x1,y1,z1],[x2,y2,z2]`` computes each port as the
map computes it (:func:`rcmskill.experiments.rcm_map.run_port`); ``python -m
rcmskill.assemble_map`` assembles the jobs into the map.
"""

from __future__ import annotations

import numpy as np

from ._common import Learned, Outcome, learn
from .rcm_map import (
    PORT_KEYS,
    SECTIONS,
    VERDICTS,
    _distance_mm,
    _verdicts,
    check,
    run_port,
    stack_ports,
    transfers,
)

__all__ = ["SECTIONS", "outcome", "run"]


def outcome(cfg, learned: Learned, result: dict) -> Outcome:
    """One port's arrays (``data/rcm_port.npz``, the layout of ``data/rcm_map.npz`` with
    G = 1) and numbers; ``python -m rcmskill.assemble_map`` assembles many into the map."""
    data = stack_ports([result])
    data.update(
        goal=np.asarray(learned.goal, dtype=float),
        rcm_original=np.asarray(cfg.rcm.original, dtype=float),
    )
    ok = bool(transfers(data, cfg.claims)[0])
    metrics = {
        "port": result["port"].tolist(),
        "learner": cfg.rcm_map.learner,
        "budget": int(cfg.rcm_map.budget),
        "distance_mm": float(_distance_mm(result["port"], cfg.rcm.original)),
        **{k: result[k] for k in PORT_KEYS},
        "optimum_passage_step": result["optimum_passage_step"],
        "on_wall": result["on_wall"],
        "feasible": result["feasible"],
        "transferred": ok,
        "verdict": VERDICTS[int(_verdicts(data, np.array([ok]))[0])],
        "reason": result["reason"],
    }
    return Outcome("rcm_port", data=data, metrics=metrics, timings=dict(result["times"]))


def run(cfg, cache=None, progress=None) -> Outcome:
    """One port of the map, ``rcm.new`` (a job of a sweep: ``python -m rcmskill.run rcm_port
    -m rcm.new=[x1,y1,z1],[x2,y2,z2]``), computed as the map computes it (:func:`run_port`)."""
    check(cfg)
    learned = learn(cfg, cache)
    return outcome(cfg, learned, run_port(cfg, learned, cfg.rcm.new, cache))
