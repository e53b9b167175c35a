"""One module per notebook: each figure's computation, from the typed config to an outcome.

``experiments.<name>.run(cfg, cache=None, progress=None)`` runs notebook ``<name>`` and returns an
:class:`Outcome`: its figures, the arrays of ``data/<name>.npz``, its metrics and the claims
checked on them. Each module's other functions are the steps its notebook calls one cell at a
time (learn the skill, run the learner, make the outcome), so a notebook and ``python -m
rcmskill.run <name>`` give the same files. :func:`rcmskill.pipeline.results.save` writes an
outcome.

Every experiment declares the config sections it reads (its ``SECTIONS``) and is handed only
those (:func:`restrict`). The long ones call ``progress(done, total)`` as their parallel loops
finish a run; the caller decides how it shows (the app's terminal lines, a bar in JupyterLab).
Nothing here changes the process when imported: BLAS threads, display formatters and the like
are the app's and the notebook's setup (:mod:`rcmskill.pipeline.notebook`).
"""

from __future__ import annotations

import importlib

from ._common import (
    Learned,
    Outcome,
    Undeclared,
    learn,
    learn_new_rcm,
    load_demonstrations,
    new_rcm_problem,
    passage,
    phantom_of,
    restrict,
    seeds,
)
from ._optimum import solve_optimum

__all__ = [
    "EXPERIMENTS",
    "INTERACTIVE",
    "learn",
    "learn_new_rcm",
    "load_demonstrations",
    "new_rcm_problem",
    "passage",
    "phantom_of",
    "solve_optimum",
    "LONG",
    "NOTEBOOKS",
    "Learned",
    "Outcome",
    "Undeclared",
    "module",
    "restrict",
    "run",
    "sections",
    "seeds",
]

#: The notebooks, in order: experiment name -> file stem under notebooks/.
NOTEBOOKS = {
    "demonstrations": "01_demonstrations",
    "gmm_basis": "02_gmm_basis",
    "gmr_regression": "03_gmr_regression",
    "pi2_original_rcm": "04_pi2_original_rcm",
    "pi2_new_rcm": "05_pi2_new_rcm",
    "robot_run": "06_robot_run",
    "learners": "07_learners",
    "rcm_map": "08_rcm_map",
}
#: Every experiment, in order: the notebooks', then those only the kernel-free runner runs.
EXPERIMENTS = (*NOTEBOOKS, "rcm_port")
#: Experiments that report progress.
LONG = ("learners", "rcm_map")
#: Notebooks that make no paper figure and that no run of the app executes (JupyterLab only).
INTERACTIVE = {"explore": "09_explore"}


def module(name: str):
    """The module of experiment ``name`` (imported when first asked for)."""
    if name not in EXPERIMENTS and name not in INTERACTIVE:
        known = [*EXPERIMENTS, *INTERACTIVE]
        raise ValueError(f"unknown experiment {name!r}; known: {known}")
    return importlib.import_module(f".{name}", __name__)


def sections(name: str) -> tuple[str, ...]:
    """The config sections experiment ``name`` reads."""
    return tuple(module(name).SECTIONS)


def run(name: str, cfg, cache=None, progress=None) -> Outcome:
    """Run experiment ``name`` on ``cfg`` (restricted to its sections)."""
    return module(name).run(restrict(cfg, sections(name), name), cache=cache, progress=progress)
