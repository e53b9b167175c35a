"""The run's ``export/skill.json``: the learned skill, in the documented ``rcmskill.skill/1`` form.

The document is :func:`rcmskill.core.export.skill_document`'s; this module assembles it from a
results folder at the end of a run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.dmp import DMP
from ..core.export import skill_document
from .results import atomic_write

__all__ = ["write_skill"]


def write_skill(results_dir: str | Path, cfg) -> Path | None:
    """Assemble ``export/skill.json`` from a results folder's arrays and the config.

    Takes the demonstrated weights from ``data/gmr_regression.npz``, the GMM from
    ``data/gmm_basis.npz`` and each task's learned weights from ``data/pi2_*_rcm.npz`` (those the
    folder holds). Returns the path, or None when the folder has no skill yet.
    """

    root = Path(results_dir)
    gmr = root / "data" / "gmr_regression.npz"
    if not gmr.exists():
        return None
    with np.load(gmr) as z:
        omega, n_steps = z["omega"], len(z["t"])
    gmm = None
    if (root / "data" / "gmm_basis.npz").exists():
        with np.load(root / "data" / "gmm_basis.npz") as z:
            gmm = {k: z[k] for k in ("priors", "means", "covariances")}
    tasks, start = {}, None
    for name in ("pi2_original_rcm", "pi2_new_rcm"):
        path = root / "data" / f"{name}.npz"
        if path.exists():
            with np.load(path) as z:
                goal = z["learned_goal"] if "learned_goal" in z.files else z["goal"]
                tasks[name.removeprefix("pi2_")] = {
                    "omega": z["omega"],
                    "goal": goal,
                    "rcm": z["rcm"],
                    "final_trajectory": z["final_trajectory"],
                }
                start = z["start"]
    if start is None:
        with np.load(gmr) as z:
            start = z["dmp_path"][0]
    dmp = DMP.from_settings(cfg.dmp, n_steps)
    doc = skill_document(
        dmp,
        start=start,
        goal=cfg.goal,
        omega=omega,
        forcing_gmm=gmm,
        tasks=tasks,
        sample_time=cfg.pi2.sample_time,
    )
    text = json.dumps(doc, indent=1) + "\n"
    path = root / "export" / "skill.json"
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))
    return path
