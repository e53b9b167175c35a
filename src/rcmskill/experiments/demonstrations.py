"""Figs. 2-3: the demonstrations, and eq. (2)'s reproductions from random starts.

Fig. 2 shows the seven demonstrations; Fig. 3 the mixture of attractors of eq. (2)
(:mod:`rcmskill.core.attractors`), fitted to them, reproducing the puncture from random starts
in the demonstrations' start box and in one twice as wide: "all the reproductions can pass
through the original RCM ... even from random initial position".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import figures
from ..core._settings import Rule, integer, setting
from ..core.attractors import AttractorSettings, Reading, fit_attractors, fit_position
from ._common import Outcome, load_demonstrations, passage, phantom_of, seeds
from .claims import Claim

__all__ = [
    "SECTIONS",
    "ReproductionSettings",
    "fit_readings",
    "outcome",
    "random_starts",
    "reproductions",
    "run",
]

#: The config sections this experiment reads.
SECTIONS = ("seed", "rcm", "goal", "demos", "gmm", "reproduction", "phantom", "claims")


@dataclass
class ReproductionSettings(AttractorSettings):
    """Fig. 3: eq. (2)'s gains (:class:`~rcmskill.core.attractors.AttractorSettings`), and the
    reproductions. The claim is checked on the first reading and the first box.

    Attributes
    ----------
    n : int
        Reproductions from random starts in each box.
    readings : list of Reading
        The readings of eq. (2) reproduced.
    box_scales : list of float
        Each start box's size, in units of the demonstrations' start box (same centre).
    """

    n: int = setting(20, rule=integer(1, 10_000))
    readings: list[Reading] = setting(
        factory=lambda: [Reading.eq2, Reading.tracking],
        rule=Rule(lambda v: len(v) >= 1 and len(set(v)) == len(v), "a non-empty list, no repeats"),
    )
    box_scales: list[float] = setting(
        factory=lambda: [1.0, 2.0],
        rule=Rule(
            lambda v: len(v) >= 1 and all(0 < float(s) <= 100 for s in v),
            "a non-empty list of scales in (0, 100]",
        ),
    )


def random_starts(cfg, X: np.ndarray) -> dict[float, np.ndarray]:
    """Fig. 3's starts: ``reproduction.n`` uniform in each box ``reproduction.box_scales`` times
    the demonstrations' start box (same centre), shape (n, 3) per box scale."""
    lo, hi = X[:, 0].min(axis=0), X[:, 0].max(axis=0)
    centre, half = (lo + hi) / 2.0, (hi - lo) / 2.0
    rng = seeds(cfg.seed)["starts"]
    n = int(cfg.reproduction.n)
    return {
        float(s): rng.uniform(centre - s * half, centre + s * half, size=(n, X.shape[2]))
        for s in cfg.reproduction.box_scales
    }


def fit_readings(cfg, X: np.ndarray) -> dict:
    """Eq. (2) fitted to the demonstrations, once per reading of ``reproduction.readings``
    (one position GMM for all; then eq2's forcing GMM)."""
    rng = seeds(cfg.seed)["position"]
    position = fit_position(X, cfg.gmm, seed=rng)
    return {
        reading: fit_attractors(
            X, reading=reading, settings=cfg.reproduction, gmm=cfg.gmm, seed=rng, position=position
        )
        for reading in cfg.reproduction.readings
    }


def reproductions(models: dict, starts: dict) -> dict:
    """Every reading from every start box: ``{(reading, scale): paths (n, n_steps, 3)}``."""
    return {(r, s): m.reproduce(x0).X for r, m in models.items() for s, x0 in starts.items()}


def outcome(cfg, X: np.ndarray, starts: dict, R: dict) -> Outcome:
    """Figs. 2-3, their arrays and metrics."""
    rcm, goal = np.asarray(cfg.rcm.original, dtype=float), np.asarray(cfg.goal, dtype=float)
    phantom = phantom_of(cfg)
    lo, hi = X[:, 0].min(axis=0), X[:, 0].max(axis=0)
    centre, half = (lo + hi) / 2.0, (hi - lo) / 2.0
    boxes = {s: (centre - s * half, centre + s * half) for s in starts}
    metrics = {"n_demonstrations": len(X), **passage(X, rcm, goal, prefix="demo_")}
    metrics["n_reproductions"] = int(cfg.reproduction.n)
    for (reading, scale), paths in R.items():
        metrics.update(passage(paths, rcm, goal, prefix=f"reproduction_{reading}_box{scale:g}_"))
    data = {"demos": X, "rcm": rcm, "goal": goal}
    for scale, x0 in starts.items():
        data[f"starts_box{scale:g}"] = x0
    for (reading, scale), paths in R.items():
        data[f"reproductions_{reading}_box{scale:g}"] = paths
    first = f"reproduction_{cfg.reproduction.readings[0]}_box{cfg.reproduction.box_scales[0]:g}_"
    c = cfg.claims
    claims = [
        Claim(
            "demonstrations_pass",
            "the demonstrations pass the incision",
            "demo_rcm_passage_mm",
            "<=",
            c.passage_mm,
        ),
        Claim(
            "demonstrations_goal",
            "the demonstrations end at the goal",
            "demo_goal_error_mm",
            "<=",
            c.goal_mm,
        ),
        Claim(
            "reproductions_pass",
            "all reproductions from random starts pass the original RCM (Fig. 3)",
            first + "rcm_passage_mm",
            "<=",
            c.passage_mm,
        ),
        Claim(
            "reproductions_goal",
            "all reproductions converge to the goal (Fig. 3)",
            first + "goal_error_mm",
            "<=",
            c.goal_mm,
        ),
    ]
    figs = {
        "fig02_demonstrations": figures.demonstrations_3d(X, phantom, rcm, goal),
        "fig03_reproductions": figures.reproductions(X, R, boxes, rcm, goal, phantom),
    }
    return Outcome("demonstrations", figures=figs, data=data, metrics=metrics).check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``demonstrations`` (Figs. 2-3) in one call."""
    X = load_demonstrations(cfg)
    starts = random_starts(cfg, X)
    return outcome(cfg, X, starts, reproductions(fit_readings(cfg, X), starts))
