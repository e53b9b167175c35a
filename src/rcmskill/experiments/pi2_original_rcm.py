"""Fig. 6: PI2 relearns the demonstrated skill through the original RCM from a disturbed start.

The task of sec. IV.B (:func:`rcmskill.learning.original_problem`): the demonstrated skill's
shape and goal disturbed by noise, relearnt under ``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t||``;
"all the samples gradually converge to the original trajectory". Beside it, a control run with
the same exploration schedule and uniform rollout weights: no learning.
"""

from __future__ import annotations

import numpy as np

from .. import figures
from ..core.geometry import polyline_distance
from ..learning.pi2 import PI2
from ..learning.result import LearningResult
from ..learning.tasks import learn, original_problem
from ._common import SKILL_SECTIONS, Learned, Outcome, learn_task, passage, seeds
from ._common import learn as learn_skill
from .claims import Claim

__all__ = ["SECTIONS", "learn_original", "original_rcm_problem", "outcome", "run"]

#: The config sections this experiment reads.
SECTIONS = (*SKILL_SECTIONS, "pi2", "learner")


def original_rcm_problem(cfg, learned: Learned, rng: np.random.Generator):
    """Fig. 6's task of the config, its disturbance drawn from ``rng``."""
    return original_problem(
        learned.skill,
        start=learned.start,
        goal=learned.goal,
        task=cfg.pi2.original,
        costs=cfg.pi2,
        rng=rng,
    )


def reference_distance(paths: np.ndarray, reference: np.ndarray, prefix: str = "") -> dict:
    """How far paths (..., n, 3) are from the demonstrated path (n, 3), in mm (the worst path).

    ``reference_spatial_rms_mm`` and ``reference_spatial_max_mm``: each sample's distance to the
    demonstrated path *as a curve* (:func:`rcmskill.core.geometry.polyline_distance`), RMS over
    the movement and largest: what Fig. 6 shows, paths in space. ``reference_rms_mm`` and
    ``reference_max_mm``: the distance to the demonstrated path's sample at the same time step,
    which also counts how early or late a path is along the curve, which the figure cannot show.
    """
    paths = np.asarray(paths, dtype=float)
    d = np.linalg.norm(paths - reference, axis=-1)
    s = polyline_distance(paths, reference)

    def rms(x):
        return 1e3 * float(np.max(np.sqrt(np.mean(x**2, axis=-1))))

    return {
        f"{prefix}reference_spatial_rms_mm": rms(s),
        f"{prefix}reference_spatial_max_mm": 1e3 * float(np.max(s)),
        f"{prefix}reference_rms_mm": rms(d),
        f"{prefix}reference_max_mm": 1e3 * float(np.max(d)),
    }


def learn_original(cfg, learned: Learned, *, control: bool = False) -> LearningResult:
    """Fig. 6's run: PI2 from the demonstrated skill with shape and goal disturbed.

    One generator (``seeds(seed)["original"]``) draws the disturbance and then every
    exploration. With ``control`` the same task (the same disturbance) is run with the same
    exploration schedule and uniform rollout weights, from its own generator, and without the
    learners' guard (which keeps the best mean: a form of learning): no learning.
    """
    rng = seeds(cfg.seed)["original"]
    problem = original_rcm_problem(cfg, learned, rng)
    if not control:
        return learn_task(cfg, problem, rng)
    return learn(
        problem,
        learner=PI2(cfg.pi2.original, uniform=True),
        rng=seeds(cfg.seed)["control"],
        guard=False,
    )


def outcome(cfg, learned: Learned, result: LearningResult, control: LearningResult) -> Outcome:
    """Fig. 6 with the demonstrated path and the control run; arrays and metrics."""
    rcm, g = np.asarray(cfg.rcm.original, dtype=float), learned.goal
    reference = learned.skill.rollout(learned.start, g).X[0]
    n = len(result.cost)
    metrics = {
        **passage(result.means[0], rcm, g, prefix="initial_"),
        **passage(result.trajectory, rcm, g),
        "n_updates": n,
        "rollouts": int(result.total_rollouts),
        "converged_at": result.converged_at,
        "cost_first": result.cost[0],
        "cost_last": result.final_cost,
        "cost_ratio": result.final_cost / result.cost[0],
        "spread_first_mm": 1e3 * result.spread[0],
        "spread_last_mm": 1e3 * result.spread[-1],
        "spread_ratio": result.spread[-1] / result.spread[0],
        "noise_ratio": result.noise[-1] / result.noise[0],
        **reference_distance(result.means[0], reference, "initial_"),
        **reference_distance(result.trajectory, reference),
        **passage(control.trajectory, rcm, g, prefix="control_"),
        **reference_distance(control.trajectory, reference, "control_"),
        "control_cost_last": control.final_cost,
        "control_spread_ratio": control.spread[-1] / control.spread[0],
    }
    metrics["learning_over_control_cost"] = result.final_cost / control.final_cost
    metrics["learning_over_control_reference"] = (
        metrics["reference_spatial_rms_mm"] / metrics["control_reference_spatial_rms_mm"]
    )
    c = cfg.claims
    claims = [
        Claim(
            "passage",
            "the learned path passes the original RCM (Fig. 6)",
            "rcm_passage_mm",
            "<=",
            c.passage_mm,
        ),
        Claim(
            "goal", "the learned path ends at the goal (Fig. 6)", "goal_error_mm", "<=", c.goal_mm
        ),
        # measured as the figure shows it: the distance to the demonstrated path as a curve, in
        # space (the per-step distance, reported beside it, also counts timing along the path)
        Claim(
            "converges_to_demonstration",
            "all the samples gradually converge to the original trajectory (Fig. 6), as a "
            "curve in space",
            "reference_spatial_rms_mm",
            "<=",
            c.reference_rms_mm,
        ),
        Claim(
            "learning_beats_control",
            "the learning, not the decaying exploration, brings the "
            "path back: closer to the demonstrated path than the control run",
            "learning_over_control_reference",
            "<",
            1.0,
        ),
    ]
    data = {
        "final_trajectory": result.trajectory,
        "reference": reference,
        "control_trajectory": control.trajectory,
        "rcm": rcm,
        "goal": g,
        "cost": result.cost,
        "control_cost": control.cost,
        "samples": result.samples.astype(np.float32),
        "means": result.means,
        "snapshot_updates": result.snapshot_updates,
        "spread": result.spread,
        "control_spread": control.spread,
        "noise": result.noise,
        "omega": result.omega,
        "learned_goal": result.goal,
        "start": learned.start,
    }
    figs = {
        "fig06_learning_original_rcm": figures.learning_process(
            result.samples,
            result.means,
            result.snapshot_updates,
            learned.demos,
            rcm,
            g,
            title="Fig. 6: learning via the original RCM",
            reference=reference,
            control=control.trajectory,
        )
    }
    return Outcome("pi2_original_rcm", figures=figs, data=data, metrics=metrics).check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``pi2_original_rcm`` (Fig. 6) in one call."""
    learned = learn_skill(cfg, cache)
    result = learn_original(cfg, learned)
    control = learn_original(cfg, learned, control=True)
    return outcome(cfg, learned, result, control)
