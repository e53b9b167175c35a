"""What the experiments share: the outcome, the seeds, the skill and the new-RCM path.

An experiment reads a typed config (:class:`rcmskill.pipeline.config.Config`, or any object
with its sections) and makes an :class:`Outcome`. The config is handed to it through
:func:`restrict`, which leaves only the sections the experiment declares (``SECTIONS``): reading
another one raises, so the pipeline can trust ``SECTIONS`` when it merges a partial rerun.
"""

from __future__ import annotations

import dataclasses
import io
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import demos as demos_mod
from ..core.dmp import DMP
from ..core.geometry import closest_approach
from ..core.skill import Skill, learn_skill
from ..learning import make
from ..learning.result import LearningResult
from ..learning.tasks import learn as learn_with_task
from ..learning.tasks import new_problem
from ..sim.phantom import Phantom
from ._cache import Cache, key
from .claims import check

__all__ = [
    "Learned",
    "Outcome",
    "Undeclared",
    "learn",
    "learn_new_rcm",
    "learn_task",
    "load_demonstrations",
    "passage",
    "phantom_of",
    "restrict",
    "seeds",
]

#: The config sections every experiment that learns the skill reads.
SKILL_SECTIONS = ("seed", "rcm", "goal", "start", "demos", "dmp", "gmm", "claims")

#: One generator per purpose, spawned from ``seed`` in this order (append only: a purpose's
#: stream never depends on those after it).
PURPOSES = ("demos", "gmm", "original", "new", "starts", "robot", "position", "control")


class Undeclared:
    """A config section an experiment did not declare: any use of it raises, naming both."""

    def __init__(self, section: str, experiment: str):
        self._where = (section, experiment)

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        section, experiment = self._where
        raise AttributeError(
            f"the experiment {experiment} reads the config section {section!r} "
            f"({section}.{name}), which its SECTIONS does not declare"
        )

    def __repr__(self) -> str:
        return f"<{self._where[0]}: not read by {self._where[1]}>"


def restrict(cfg, sections, experiment: str):
    """A copy of ``cfg`` with only ``sections`` (the rest :class:`Undeclared`).

    Parameters
    ----------
    cfg : dataclass instance
        The typed config.
    sections : sequence of str
        The top-level fields the experiment reads.
    experiment : str
        Its name, for the message.
    """
    names = [f.name for f in dataclasses.fields(cfg)]
    unknown = sorted(set(sections) - set(names))
    if unknown:
        raise ValueError(f"{experiment}: SECTIONS names {unknown}, which the config lacks")
    hidden = {n: Undeclared(n, experiment) for n in names if n not in sections}
    return dataclasses.replace(cfg, **hidden)


def _ignore_interrupts() -> None:
    """A worker's start: Ctrl-C (SIGINT to the terminal's process group) is the parent's to
    handle, which then stops every worker; a worker that took it too would print a traceback
    from wherever it was."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: What joblib warns when its generator of results is closed before its end (a Ctrl-C or an
#: error in the loop): the run stops with its own one line, the count of dropped tasks is noise.
_STOPPED_EARLY = r"\d+ tasks (have been successfully executed but not used|which were still)"


def parallel(n_jobs: int):
    """A joblib ``Parallel`` of ``n_jobs`` processes yielding results as they finish, whose
    workers leave Ctrl-C to the parent (the loops of ``learners`` and ``rcm_map``), and that
    stops without joblib's warning about the tasks it drops."""
    from joblib import Parallel

    class Quiet(Parallel):
        def __call__(self, iterable):
            return _quiet(super().__call__(iterable))

    return Quiet(
        n_jobs=int(n_jobs),
        return_as="generator_unordered",
        initializer=_ignore_interrupts,  # passed to the loky backend
    )


def _quiet(results):
    """``results`` (joblib's generator), without its warning when closed early."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=_STOPPED_EARLY, category=UserWarning)
        yield from results


def phantom_of(cfg) -> Phantom:
    """The phantom of the config (its upper wall through ``rcm.original``)."""
    return Phantom(cfg.rcm.original, cfg.phantom)


def seeds(seed: int) -> dict[str, np.random.Generator]:
    """One generator per purpose, all from ``seed`` (:data:`PURPOSES`)."""
    children = np.random.SeedSequence(int(seed)).spawn(len(PURPOSES))
    return {k: np.random.default_rng(c) for k, c in zip(PURPOSES, children, strict=True)}


@dataclass
class Outcome:
    """What one notebook makes: figures, arrays, metrics and the claims checked on them.

    Attributes
    ----------
    name : str
        The notebook's name (``pi2_new_rcm``): ``data/<name>.npz`` and its ``metrics.json`` entry.
    figures : dict of str to matplotlib Figure
        ``figNN_what`` -> figure (saved as PNG and PDF).
    data : dict of str to ndarray
        Saved together as ``data/<name>.npz``.
    metrics : dict
        Deterministic measurements (the same config gives the same numbers).
    claims : dict
        Each claim's verdict (:func:`rcmskill.experiments.claims.check`).
    animations : dict of str to (frames, fps)
    timings : dict of str to float
        Wall times and speeds, which differ from run to run (kept out of ``metrics``).
    files : dict of str to str or bytes
        Other files by path relative to the results folder (the robot's exports).
    """

    name: str
    figures: dict = field(default_factory=dict)
    data: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    claims: dict = field(default_factory=dict)
    animations: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)

    def check(self, claims) -> Outcome:
        """Check ``claims`` against the metrics; returns ``self``."""
        self.claims = check(claims, self.metrics)
        return self

    @property
    def failed_claims(self) -> list[str]:
        return [name for name, c in self.claims.items() if not c["passed"]]

    def __repr__(self) -> str:
        return (
            f"Outcome({self.name!r}: figures {sorted(self.figures)}, data {sorted(self.data)}, "
            f"{len(self.metrics)} metrics, claims missed {self.failed_claims})"
        )

    def _repr_markdown_(self) -> str:
        rows = [f"**{self.name}**: {len(self.figures)} figure(s), {len(self.data)} array(s)", ""]
        if self.claims:
            rows += ["| claim | metric | value | needs | |", "| --- | --- | --- | --- | --- |"]
            for name, c in self.claims.items():
                v = c["value"]
                shown = f"{v:.4g}" if isinstance(v, float) else str(v)
                mark = "met" if c["passed"] else "**MISSED**"
                rows.append(
                    f"| {name} | {c['metric']} | {shown} | {c['op']} {c['threshold']:g} | {mark} |"
                )
        return "\n".join(rows)


@dataclass(frozen=True)
class Learned:
    """The demonstrations, the skill learned from them, and the start and goal of the tasks."""

    demos: np.ndarray
    skill: Skill
    start: np.ndarray
    goal: np.ndarray


def _skill_key(cfg) -> str:
    return key(
        asdict(cfg.demos), asdict(cfg.dmp), asdict(cfg.gmm), cfg.rcm.original, cfg.goal, cfg.seed
    )


def _dump_skill(value, path: Path) -> None:
    demos, skill = value
    path.write_text(json.dumps({"demos": demos.tolist(), "skill": skill.to_dict()}))


def _load_skill(path: Path):
    d = json.loads(path.read_text())
    return np.asarray(d["demos"], dtype=float), Skill.from_dict(d["skill"])


def load_demonstrations(cfg) -> np.ndarray:
    """The demonstrations the config names (synthetic or files), shape (n_demos, n_samples, 3)."""
    return demos_mod.from_settings(
        cfg.demos, rcm=cfg.rcm.original, goal=cfg.goal, seed=seeds(cfg.seed)["demos"]
    )


def learn(cfg, cache: str | Path | None = None) -> Learned:
    """Demonstrations to skill (sec. III.A-C, eqs. 1-10).

    Loads or synthesises the demonstrations, fits the forcing term's GMM by EM, regresses it by
    GMR and fits the DMP's weights. ``cfg.start`` null means the skill's own start, the
    demonstrations' mean start.

    Parameters
    ----------
    cfg : rcmskill.pipeline.config.Config
    cache : path, optional
        The run's cache folder (:class:`~rcmskill.experiments._cache.Cache`); None computes.
    """

    def compute():
        X = load_demonstrations(cfg)
        dmp = DMP.from_settings(cfg.dmp, X.shape[1])
        goal = np.asarray(cfg.goal, dtype=float)
        return X, learn_skill(X, dmp=dmp, settings=cfg.gmm, goal=goal, seed=seeds(cfg.seed)["gmm"])

    X, skill = Cache(cache).get("skill", _skill_key(cfg), compute, _dump_skill, _load_skill)
    start = skill.start if cfg.start is None else np.asarray(cfg.start, dtype=float)
    return Learned(X, skill, start, np.asarray(cfg.goal, dtype=float))


_RESULT_ARRAYS = (
    "cost",
    "rollouts",
    "spread",
    "noise",
    "snapshot_updates",
    "samples",
    "means",
    "theta",
    "trajectory",
    "omega",
    "goal",
)


def _dump_result(result: LearningResult, path: Path) -> None:
    arrays = {k: getattr(result, k) for k in _RESULT_ARRAYS}
    scalars = {
        "final_cost": result.final_cost,
        "total_rollouts": result.total_rollouts,
        "converged_at": result.converged_at,
    }
    buf = io.BytesIO()
    np.savez(buf, scalars=np.array(json.dumps(scalars)), **arrays)
    path.write_bytes(buf.getvalue())


def _load_result(path: Path) -> LearningResult:
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in _RESULT_ARRAYS}
        scalars = json.loads(str(z["scalars"]))
    return LearningResult(**arrays, **scalars)


def learn_task(cfg, problem, rng: np.random.Generator, callback=None) -> LearningResult:
    """Learn ``problem`` with the configured learner (``learner``: the paper's PI2 by default).

    PI2 takes the task's own settings (``problem.task``: ``pi2.original`` or ``pi2.new``);
    another learner its own (the ``learner`` section), with the task's budget
    (``n_updates * n_rollouts`` rollouts), initial exploration and snapshots
    (:func:`rcmskill.learning.learn`).
    """
    name = cfg.learner.name
    learner = None if name == "pi2" else make(name, cfg.learner)
    return learn_with_task(problem, learner=learner, rng=rng, callback=callback)


def new_rcm_problem(cfg, learned: Learned, port=None, rcm_cost=None):
    """The new-RCM task of the config (Figs. 7-9): its skill, start, goal, port, settings."""
    return new_problem(
        learned.skill,
        rcm_new=cfg.rcm.new if port is None else port,
        start=learned.start,
        goal=learned.goal,
        task=cfg.pi2.new,
        costs=cfg.pi2,
        rcm_cost=rcm_cost,
    )


def learn_new_rcm(
    cfg, learned: Learned, cache: str | Path | None = None, callback=None
) -> LearningResult:
    """The configured learner (the paper's PI2) on the new-RCM task (Figs. 7-9).

    The same run feeds Figs. 7-9 and the robot (Figs. 10-11); in one app run it is computed once.
    ``callback``: see :meth:`rcmskill.learning.base.Learner.run` (a run with one is not cached).
    """

    def compute():
        problem = new_rcm_problem(cfg, learned)
        return learn_task(cfg, problem, seeds(cfg.seed)["new"], callback=callback)

    if callback is not None:
        return compute()
    return Cache(cache).get("new_rcm", _new_rcm_key(cfg), compute, _dump_result, _load_result)


def _new_rcm_key(cfg) -> str:
    return key(_skill_key(cfg), asdict(cfg.pi2), asdict(cfg.learner), cfg.rcm.new, cfg.start)


def learned_new_rcm(cfg, cache: str | Path | None) -> LearningResult | None:
    """The new-RCM run (:func:`learn_new_rcm`) if this run's cache holds it, else None."""
    return Cache(cache).peek("new_rcm", _new_rcm_key(cfg), _load_result)


def passage(paths: np.ndarray, point, goal, prefix: str = "") -> dict[str, float]:
    """Closest approach to ``point`` and end error to ``goal``, in mm (the worst over paths).

    Parameters
    ----------
    paths : ndarray, shape (..., n_steps, 3)
    point, goal : array_like, shape (3,)
    prefix : str
        Prepended to the keys ``rcm_passage_mm`` and ``goal_error_mm``.
    """
    d, _ = closest_approach(paths, np.asarray(point, dtype=float))
    e = np.linalg.norm(np.asarray(paths)[..., -1, :] - np.asarray(goal, dtype=float), axis=-1)
    return {
        f"{prefix}rcm_passage_mm": 1e3 * float(np.max(d)),
        f"{prefix}goal_error_mm": 1e3 * float(np.max(e)),
    }
