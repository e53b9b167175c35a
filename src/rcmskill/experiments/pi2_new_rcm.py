"""Figs. 7-9: PI2 adapts the skill to the new RCM, never demonstrated, beside the task's optimum.

The task of sec. IV.B (:func:`rcmskill.learning.new_problem`): ``r_t = eta_1 ||d_X|| + eta_2
||Xdd_t|| + eta_3 ||X - P_RCM^new||``, the eta_3 term read as a via point; the literal per-step
reading is learned beside it for Fig. 9 (``pi2.new.compare_per_step``), and the task's global
optimum (:mod:`rcmskill.learning.optimum`) is Fig. 9's yardstick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import figures
from ..core.geometry import distance_to_segment
from ..learning.result import LearningResult
from ..learning.tasks import NewTask
from ._common import (
    SKILL_SECTIONS,
    Learned,
    Outcome,
    learn,
    learn_new_rcm,
    learn_task,
    new_rcm_problem,
    passage,
    seeds,
)
from ._optimum import solve_optimum
from .claims import Claim

__all__ = ["SECTIONS", "NewTaskRun", "learn_literal", "outcome", "run"]

#: The config sections this experiment reads.
SECTIONS = (*SKILL_SECTIONS, "pi2", "learner")


@dataclass
class NewTaskRun(NewTask):
    """The new-RCM task (:class:`~rcmskill.learning.tasks.NewTask`), and Fig. 9's comparison.

    Attributes
    ----------
    compare_per_step : bool
        Learn the literal per-step reading of the eta_3 term beside the task (Fig. 9).
    """

    compare_per_step: bool = True


def learn_literal(cfg, learned: Learned) -> LearningResult | None:
    """The literal per-step reading of the eta_3 term, run beside (``pi2.new.compare_per_step``),
    with the same settings and seed; None when not asked for."""
    if not cfg.pi2.new.compare_per_step:
        return None
    problem = new_rcm_problem(cfg, learned, rcm_cost="per_step")
    return learn_task(cfg, problem, seeds(cfg.seed)["new"])


def _line_distance(path: np.ndarray, start, through, goal) -> np.ndarray:
    return np.minimum(
        distance_to_segment(path, start, through), distance_to_segment(path, through, goal)
    )


def outcome(
    cfg, learned: Learned, result: LearningResult, literal: LearningResult | None, optimum: dict
) -> Outcome:
    """Figs. 7-9, their arrays and metrics; ``optimum`` the task's optimum
    (:func:`rcmskill.experiments.learners.solve_optimum`), Fig. 9's yardstick."""
    rcm_new, rcm0, g = (
        np.asarray(p, dtype=float) for p in (cfg.rcm.new, cfg.rcm.original, cfg.goal)
    )
    line = _line_distance(result.trajectory, learned.start, rcm_new, g)
    line0 = _line_distance(result.means[0], learned.start, rcm_new, g)
    metrics = {
        **passage(result.means[0], rcm_new, g, prefix="initial_"),
        **passage(result.trajectory, rcm_new, g),
        **passage(result.samples[-1], rcm_new, g, prefix="last_samples_"),
        "n_updates": len(result.cost),
        "rollouts": int(result.total_rollouts),
        "converged_at": result.converged_at,
        "cost_first": result.cost[0],
        "cost_last": result.final_cost,
        "cost_ratio": result.final_cost / result.cost[0],
        "line_distance_max_mm": 1e3 * float(line.max()),
        "line_distance_mean_mm": 1e3 * float(line.mean()),
        "initial_line_distance_max_mm": 1e3 * float(line0.max()),
        "spread_ratio": result.spread[-1] / result.spread[0],
        "noise_ratio": result.noise[-1] / result.noise[0],
        "optimum": float(optimum["cost"]),
        "cost_over_optimum": result.final_cost / float(optimum["cost"]),
        "learner": cfg.learner.name,
    }
    for u, m in zip(result.snapshot_updates, result.means, strict=True):
        d = _line_distance(m, learned.start, rcm_new, g)
        metrics[f"update{int(u) + 1}_line_distance_max_mm"] = 1e3 * float(d.max())
    c = cfg.claims
    claims = [
        Claim(
            "passage",
            "PI2 adapts the skill to pass the new RCM (Figs. 7-8)",
            "rcm_passage_mm",
            "<=",
            c.passage_mm,
        ),
        Claim(
            "goal", "... and still ends at the goal (Figs. 7-8)", "goal_error_mm", "<=", c.goal_mm
        ),
        Claim(
            "last_samples_pass",
            "the last update's samples pass the new RCM (Fig. 8)",
            "last_samples_rcm_passage_mm",
            "<=",
            c.passage_mm,
        ),
        Claim("cost_falls", "the cost falls with the iterations (Fig. 9)", "cost_ratio", "<", 1.0),
    ]
    data = {
        "final_trajectory": result.trajectory,
        "rcm": rcm_new,
        "goal": g,
        "cost": result.cost,
        "samples": result.samples.astype(np.float32),
        "means": result.means,
        "snapshot_updates": result.snapshot_updates,
        "spread": result.spread,
        "noise": result.noise,
        "omega": result.omega,
        "start": learned.start,
        "optimum_cost": np.array(optimum["cost"]),
        "optimum_path": optimum["path"],
    }
    others = {}
    if literal is not None:
        metrics.update(passage(literal.trajectory, rcm_new, g, prefix="per_step_"))
        data.update(per_step_trajectory=literal.trajectory, per_step_cost=literal.cost)
        others["literal per-step reading"] = literal.cost
    figs = {
        "fig07_learning_new_rcm": figures.learning_process(
            result.samples,
            result.means,
            result.snapshot_updates,
            learned.demos,
            rcm0,
            g,
            new_rcm=rcm_new,
            title="Fig. 7: learning via the new RCM",
        ),
        "fig08_last_samples_new_rcm": figures.last_samples(
            result.samples[-1], result.means[-1], rcm0, rcm_new, g
        ),
        "fig09_cost_new_rcm": figures.cost_by_iteration(
            result.cost, label="via-point reading", others=others, optimum=float(optimum["cost"])
        ),
    }
    return Outcome("pi2_new_rcm", figures=figs, data=data, metrics=metrics).check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``pi2_new_rcm`` (Figs. 7-9) in one call."""
    learned = learn(cfg, cache)
    result = learn_new_rcm(cfg, learned, cache)
    optimum = solve_optimum(cfg, "new_rcm", new_rcm_problem(cfg, learned), cache)
    return outcome(cfg, learned, result, learn_literal(cfg, learned), optimum)
