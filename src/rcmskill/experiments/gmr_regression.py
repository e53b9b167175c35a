"""Fig. 5: the forcing term's GMR mean and 2-sigma band (eq. 10), and the DMP fitted to it."""

from __future__ import annotations

import numpy as np

from .. import figures
from ._common import SKILL_SECTIONS, Learned, Outcome, learn, passage
from .claims import Claim

__all__ = ["SECTIONS", "outcome", "run"]

#: The config sections this experiment reads.
SECTIONS = SKILL_SECTIONS


def outcome(cfg, learned: Learned) -> Outcome:
    """Fig. 5: the forcing targets, the GMR mean and its 2-sigma band (eq. 10), and the DMP
    rolled out with the weights fitted to that mean."""
    skill, X, g = learned.skill, learned.demos, learned.goal
    rcm = np.asarray(cfg.rcm.original, dtype=float)
    t = skill.time
    F = skill.dmp.forcing_targets(X, np.broadcast_to(g, (len(X), 3)))
    sd = np.sqrt(np.diagonal(skill.forcing_cov, axis1=1, axis2=2))
    exact = skill.forcing_gmr().predict(t, covariance="exact")[1]
    sd_exact = np.sqrt(np.diagonal(exact, axis1=1, axis2=2))
    path = skill.rollout(learned.start).X[0]
    inside = np.abs(F - skill.forcing_mean)
    metrics = {
        "gmr_mean_rms_error_mm": 1e3
        * float(np.sqrt(np.mean((skill.forcing_mean - F.mean(0)) ** 2))),
        "two_sigma_coverage": float(np.mean(inside <= 2 * sd)),
        "two_sigma_coverage_exact": float(np.mean(inside <= 2 * sd_exact)),
        "covariance": cfg.gmm.covariance,
        **passage(path, rcm, g, prefix="dmp_"),
    }
    c = cfg.claims
    claims = [
        Claim(
            "dmp_pass",
            "the DMP fitted to the GMR passes the RCM",
            "dmp_rcm_passage_mm",
            "<=",
            c.passage_mm,
        ),
        Claim(
            "dmp_goal",
            "the DMP fitted to the GMR ends at the goal",
            "dmp_goal_error_mm",
            "<=",
            c.goal_mm,
        ),
    ]
    data = {
        "t": t,
        "forcing": F,
        "mean": skill.forcing_mean,
        "covariance": skill.forcing_cov,
        "dmp_path": path,
        "omega": skill.omega,
    }
    figs = {"fig05_gmr_regression": figures.forcing_regression(t, F, skill.forcing_mean, sd)}
    return Outcome("gmr_regression", figures=figs, data=data, metrics=metrics).check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``gmr_regression`` (Fig. 5) in one call."""
    return outcome(cfg, learn(cfg, cache))
