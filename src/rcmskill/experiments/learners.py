"""Fig. 12 (beyond the paper): every learner against the optimum of each task's cost.

PI2, PI-BB, PI2-CMA and CMA-ES (:mod:`rcmskill.learning`) on both tasks of sec. IV.B, from the
same start, with the same cost, held start, initial exploration and budget, each over unseen
learner seeds; each task's optimum (:mod:`rcmskill.learning.optimum`) is the yardstick.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import figures
from ..core._settings import Rule, integer, positive, setting
from ..core.geometry import closest_approach
from ..learning import LEARNERS, LearnerName, make
from ..learning.cma_es import CMAESSettings
from ..learning.pi2_cma import PI2CMASettings
from ..learning.pibb import PIBBSettings
from ..learning.problem import Problem
from ..learning.result import LearningResult, cost_at
from ._common import SKILL_SECTIONS, Learned, Outcome, learn, new_rcm_problem, parallel, seeds
from ._optimum import solve_optimum
from .claims import Claim
from .pi2_original_rcm import original_rcm_problem

__all__ = [
    "SECTIONS",
    "TASKS",
    "ComparisonSettings",
    "checkpoints",
    "compare",
    "outcome",
    "run",
    "run_learner",
    "solve_optima",
    "task_problems",
]

#: The config sections this experiment reads.
SECTIONS = (*SKILL_SECTIONS, "pi2", "learners")
#: The two tasks, in the order of the arrays.
TASKS = ("new_rcm", "original_rcm")


def _distinct(v) -> bool:
    return len(v) >= 1 and len(set(v)) == len(v)


@dataclass
class ComparisonSettings:
    """The learners' comparison (Fig. 12), the ``learners`` section's defaults.

    Every learner but PI2 (whose settings are the tasks' own) has its settings here.

    Attributes
    ----------
    names : list of LearnerName
        The learners compared on both tasks.
    seeds : list of int
        Learner seeds, none of them used to choose a setting (the tuning seeds are 0-3 and
        1000-1003).
    budget : int
        Exploration rollouts of each run.
    n_checkpoints : int
        Rollout counts the curves are read at, spaced logarithmically from
        ``first_checkpoint`` to the budget.
    first_checkpoint : int
        The first of them.
    target_rollouts : int
        The claim's budget: at most ``target_ratio`` times the optimum by then.
    target_ratio : float
        The claim's ratio to the optimum.
    n_jobs : int
        Runs at once (joblib).
    pibb, pi2_cma, cma_es : settings
        Each learner's settings.
    """

    names: list[LearnerName] = setting(
        factory=lambda: [LearnerName(n) for n in LEARNERS],
        rule=Rule(_distinct, "distinct learner names"),
    )
    seeds: list[int] = setting(
        factory=lambda: list(range(100, 110)),
        rule=Rule(
            lambda v: _distinct(v) and all(integer(0).holds(s) for s in v),
            "distinct integers >= 0",
        ),
    )
    budget: int = setting(10000, rule=integer(1, 10_000_000))
    n_checkpoints: int = setting(25, rule=integer(1, 10_000))
    first_checkpoint: int = setting(100, rule=integer(1))
    target_rollouts: int = setting(5000, rule=integer(1))
    target_ratio: float = setting(2.0, rule=positive)
    n_jobs: int = setting(2, rule=integer(1, 1024))
    pibb: PIBBSettings = dataclasses.field(default_factory=PIBBSettings)
    pi2_cma: PI2CMASettings = dataclasses.field(default_factory=PI2CMASettings)
    cma_es: CMAESSettings = dataclasses.field(default_factory=CMAESSettings)


def task_problems(cfg, learned: Learned) -> dict[str, Problem]:
    """Both tasks as problems: Fig. 6's (its disturbance drawn as notebook 04 draws it) and the
    new-RCM task of Figs. 7-9."""
    return {
        "new_rcm": new_rcm_problem(cfg, learned),
        "original_rcm": original_rcm_problem(cfg, learned, seeds(cfg.seed)["original"]),
    }


def solve_optima(cfg, problems: dict, cache=None) -> dict:
    """:func:`solve_optimum` of every task of ``problems``, by task."""
    return {t: solve_optimum(cfg, t, problems[t], cache) for t in TASKS}


def checkpoints(settings) -> np.ndarray:
    """The rollout counts the curves are read at: log-spaced to the budget, and the target."""
    c = np.geomspace(settings.first_checkpoint, settings.budget, settings.n_checkpoints)
    c = np.r_[np.round(c), settings.target_rollouts]
    return np.unique(c[c <= settings.budget].astype(int))


def run_learner(
    cfg, name: str, problem: Problem, task: str, seed: int, snapshots=(), callback=None
) -> LearningResult:
    """One learner on one task with one learner seed, to ``learners.budget`` rollouts.

    Every learner starts from the task's ``theta0`` with the task's initial exploration
    (``pi2.<task>.noise`` and ``goal_noise``); PI2 keeps the task's own settings (``n_rollouts``,
    ``lam``, ``noise_decay``), the others theirs (``learners.<name>``). The generator is seeded
    by (seed, task, learner). ``callback``: see :meth:`rcmskill.learning.base.Learner.run`.
    """
    t = cfg.pi2.new if task == "new_rcm" else cfg.pi2.original
    rng = np.random.default_rng([int(seed), TASKS.index(task), list(LEARNERS).index(name)])
    budget = int(cfg.learners.budget)
    learner = make(name, t if name == "pi2" else getattr(cfg.learners, name))
    return learner.run(
        problem,
        budget=budget,
        noise=t.noise,
        goal_noise=t.goal_noise,
        rng=rng,
        snapshots=snapshots,
        callback=callback,
    )


def _one(cfg, name, problem, task, seed, points):
    result = run_learner(cfg, name, problem, task, seed)
    rcm = problem.rcm if problem.rcm is not None else np.asarray(cfg.rcm.original, dtype=float)
    passage = float(closest_approach(result.trajectory, rcm)[0])
    goal = float(np.linalg.norm(result.trajectory[-1] - problem.goal))
    return (task, name, seed), (cost_at(result, points), result.theta, passage, goal)


def compare(cfg, problems: dict, progress=None) -> dict:
    """Every learner of ``learners.names`` on both tasks over ``learners.seeds``, in parallel.

    Returns
    -------
    dict
        ``rollouts`` (C,); per task ``cost`` (L, S, C), ``theta`` (L, S, P), ``passage_mm``
        and ``goal_mm`` (L, S).
    """
    from joblib import delayed

    s = cfg.learners
    points = checkpoints(s)
    jobs = [(task, n, seed) for task in TASKS for n in s.names for seed in s.seeds]
    out = {}
    for k, value in parallel(int(s.n_jobs))(
        delayed(_one)(cfg, n, problems[t], t, seed, points) for t, n, seed in jobs
    ):
        out[k] = value
        if progress is not None:
            progress(len(out), len(jobs))
    result = {"rollouts": points}
    for task in TASKS:
        rows = [[out[task, n, seed] for seed in s.seeds] for n in s.names]
        result[task] = {
            "cost": np.array([[r[0] for r in row] for row in rows]),
            "theta": np.array([[r[1] for r in row] for row in rows]),
            "passage_mm": 1e3 * np.array([[r[2] for r in row] for row in rows]),
            "goal_mm": 1e3 * np.array([[r[3] for r in row] for row in rows]),
        }
    return result


def _first_within(ratio: np.ndarray, points: np.ndarray, within: float) -> np.ndarray:
    """Per seed, the first checkpoint at which the cost is at most ``within`` x the optimum."""
    hit = ratio <= within
    first = np.where(hit.any(axis=-1), points[np.argmax(hit, axis=-1)], np.inf)
    return first


def outcome(cfg, learned: Learned, problems: dict, optima: dict, comparison: dict) -> Outcome:
    """Fig. 12, ``data/learners.npz``, the metrics and the claim of the comparison."""
    s = cfg.learners
    points = comparison["rollouts"]
    names = list(s.names)
    data = {
        "learners": np.array(names),
        "seeds": np.array(s.seeds, dtype=int),
        "rollouts": points,
        "start": learned.start,
        "goal": learned.goal,
        "rcm_original": np.asarray(cfg.rcm.original, dtype=float),
        "rcm_new": np.asarray(cfg.rcm.new, dtype=float),
    }
    metrics, timings, paths = {}, {}, {}
    target = int(np.searchsorted(points, s.target_rollouts))
    for task in TASKS:
        problem, opt, c = problems[task], optima[task], comparison[task]
        base, jac = problem.path_affine()
        A, b = problem.constraints()
        data.update(
            {
                f"{task}_cost": c["cost"],
                f"{task}_optimum": np.array(opt["cost"]),
                f"{task}_theta_optimum": opt["theta"],
                f"{task}_theta_final": c["theta"],
                f"{task}_path_base": base,
                f"{task}_path_jacobian": jac,
                f"{task}_fixed_matrix": A,
                f"{task}_fixed_value": b,
                f"{task}_passage_mm": c["passage_mm"],
                f"{task}_goal_mm": c["goal_mm"],
            }
        )
        metrics[f"{task}_optimum"] = float(opt["cost"])
        metrics[f"{task}_optimum_passage_step"] = int(opt["passage_step"])
        timings[f"{task}_optimum_solve_s"] = float(opt["solve_s"])
        ratio = c["cost"] / opt["cost"]  # (L, S, C)
        finals = {}
        for i, name in enumerate(names):
            first = _first_within(ratio[i], points, s.target_ratio)
            median_first = float(np.median(first))
            metrics[f"{task}_{name}_cost_ratio_median"] = float(np.median(ratio[i, :, -1]))
            metrics[f"{task}_{name}_cost_ratio_worst"] = float(np.max(ratio[i, :, -1]))
            metrics[f"{task}_{name}_cost_ratio_at_target_median"] = float(
                np.median(ratio[i, :, target])
            )
            metrics[f"{task}_{name}_rollouts_to_2x_median"] = (
                None if not np.isfinite(median_first) else int(median_first)
            )
            metrics[f"{task}_{name}_passage_mm_worst"] = float(np.max(c["passage_mm"][i]))
            # the path of the seed with the median final cost, for the figure
            k = int(np.argsort(ratio[i, :, -1])[len(s.seeds) // 2])
            finals[name] = base + np.tensordot(c["theta"][i, k], jac, 1)
        paths[task] = {"optimum": opt["path"], **finals}
    free = [n for n in names if n != "pi2"]
    if free:
        best = min(free, key=lambda n: metrics[f"new_rcm_{n}_cost_ratio_at_target_median"])
        metrics["new_rcm_best_model_free"] = best
        metrics["new_rcm_best_ratio_at_target"] = metrics[
            f"new_rcm_{best}_cost_ratio_at_target_median"
        ]
        metrics["new_rcm_best_passage_mm_worst"] = metrics[f"new_rcm_{best}_passage_mm_worst"]
    claims = [
        Claim(
            "a_learner_within_2x",
            f"a model-free learner reaches at most {s.target_ratio:g}x the "
            f"optimum within {s.target_rollouts} rollouts on the new-RCM task (median over seeds)",
            "new_rcm_best_ratio_at_target",
            "<=",
            float(s.target_ratio),
        ),
        Claim(
            "its_passage",
            "... with its passage of the port within 0.1 mm",
            "new_rcm_best_passage_mm_worst",
            "<=",
            0.1,
        ),
    ]
    fig = figures.learners(
        points,
        {t: comparison[t]["cost"] / optima[t]["cost"] for t in TASKS},
        names,
        paths,
        {"new_rcm": np.asarray(cfg.rcm.new), "original_rcm": np.asarray(cfg.rcm.original)},
        learned.goal,
        targets={"new_rcm": (s.target_rollouts, s.target_ratio)},  # the claim's task
    )
    out = Outcome(
        "learners", figures={"fig12_learners": fig}, data=data, metrics=metrics, timings=timings
    )
    return out.check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``learners`` (Fig. 12) in one call; ``progress(done, total)`` after each run."""
    learned = learn(cfg, cache)
    problems = task_problems(cfg, learned)
    optima = solve_optima(cfg, problems, cache)
    comparison = compare(cfg, problems, progress)
    return outcome(cfg, learned, problems, optima, comparison)
