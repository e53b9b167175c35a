"""The run's ``export/skill.json``: the learned skill, in the documented ``rcmskill.skill/1`` form.

The document is :func:`rcmskill.core.export.skill_document`'s; this module assembles it from a
results folder at the end of a run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.export import skill_document
from .results import atomic_write

__all__ = ["write_skill"]


def write_skill(results_dir: str | Path, cfg, cache: str | Path | None = None) -> Path:
    """Assemble ``export/skill.json`` for a run, whichever notebooks it ran.

    The demonstrated skill (its weights, its forcing term's GMM, start and goal) is the run's
    (:func:`rcmskill.experiments.learn`: read from the run's cache, where every notebook that
    learned it left it, or learned here). Each task it learned is added: from
    ``data/pi2_*_rcm.npz`` where the folder holds it, else the new-RCM run from the run's cache
    (a run of ``robot_run`` alone learns it too).
    """
    from ..experiments import learn
    from ..experiments._common import learned_new_rcm

    root = Path(results_dir)
    learned = learn(cfg, cache)
    skill = learned.skill
    fit = skill.forcing
    gmm = {"priors": fit.priors, "means": fit.means, "covariances": fit.covariances}
    tasks = {}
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
    if "new_rcm" not in tasks:
        result = learned_new_rcm(cfg, cache)
        if result is not None:
            tasks["new_rcm"] = {
                "omega": result.omega,
                "goal": result.goal,
                "rcm": np.asarray(cfg.rcm.new, dtype=float),
                "final_trajectory": result.trajectory,
            }
    doc = skill_document(
        skill.dmp,
        start=learned.start,
        goal=learned.goal,
        omega=skill.omega,
        forcing_gmm=gmm,
        tasks=tasks,
        sample_time=cfg.pi2.sample_time,
    )
    text = json.dumps(doc, indent=1) + "\n"
    path = root / "export" / "skill.json"
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))
    return path
