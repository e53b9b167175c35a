"""A task's optimum (:func:`rcmskill.learning.optimum.solve`), cached for the run."""

from __future__ import annotations

import io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ._cache import Cache, key
from ._common import _skill_key

__all__ = ["solve_optimum"]


def solve_optimum(cfg, task: str, problem, cache=None, *, workers: int = 1, callback=None) -> dict:
    """The optimum of a task's own cost, cached per run (one solve per task and port).

    Parameters
    ----------
    cfg : rcmskill.pipeline.config.Config
        The sections that make the task: the skill's, ``pi2``, ``rcm.new``, ``start``.
    task : str
        ``new_rcm`` or ``original_rcm``.
    problem : rcmskill.learning.problem.Problem
        The task (its port is ``cfg.rcm.new`` for ``new_rcm``).
    cache : path, optional
        The run's cache folder.
    workers, callback
        As for :func:`rcmskill.learning.optimum.solve` (``workers`` other than 1 is part of
        the cache's key: its search may end at another local minimum).

    Returns
    -------
    dict
        ``cost``, ``theta`` (n_params,), ``path`` (n_steps, 3), ``passage_step`` (-1 for none),
        ``solve_s``.
    """

    def compute():
        from ..learning import optimum

        opt = optimum.solve(problem, workers=workers, callback=callback)
        return {
            "cost": opt.cost,
            "theta": opt.theta,
            "path": opt.path,
            "passage_step": -1 if opt.passage_step is None else int(opt.passage_step),
            "solve_s": opt.solve_time,
        }

    def dump(value, path: Path):
        buf = io.BytesIO()
        np.savez(buf, **{k: np.asarray(v) for k, v in value.items()})
        path.write_bytes(buf.getvalue())

    def load(path: Path):
        with np.load(path) as z:
            return {k: (z[k] if z[k].ndim else z[k].item()) for k in z.files}

    extra = asdict(cfg.pi2) | {"rcm_new": cfg.rcm.new, "start": cfg.start}
    if workers != 1:
        extra["workers"] = int(workers)
    digest = key(_skill_key(cfg), task, json.dumps(extra, sort_keys=True, default=str))
    return Cache(cache).get(f"optimum_{task}", digest, compute, dump, load)
