"""Structured-config schemas of the Hydra app (``conf/``), registered in Hydra's ConfigStore.

Every YAML file under ``conf/`` extends one of these dataclasses, so a
misspelt or ill-typed key fails when the config is composed, before anything
runs. The defaults here are the paper's (sec. IV and METHOD.md); the ``quick``
profile overrides a few of them for CI.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from . import paper

__all__ = ["NOTEBOOKS", "Config", "register"]

#: The notebooks, in order: name -> file stem under notebooks/.
NOTEBOOKS = {
    "demonstrations": "01_demonstrations",
    "gmm_basis": "02_gmm_basis",
    "gmr_regression": "03_gmr_regression",
    "pi2_original_rcm": "04_pi2_original_rcm",
    "pi2_new_rcm": "05_pi2_new_rcm",
    "robot_run": "06_robot_run",
}


def _vec(values) -> Any:
    return field(default_factory=lambda: [float(v) for v in values])


@dataclass
class SyntheticDemos:
    """The synthetic demonstrator (:func:`rcmskill.demos.record`)."""

    kind: str = "synthetic"
    n_demos: int = paper.N_DEMOS
    n_samples: int = paper.N_SAMPLES
    start_above_rcm: list[float] = _vec(paper.START_ABOVE_RCM)
    start_radius: float = paper.START_RADIUS
    duration_range: list[float] = _vec((0.9, 1.3))
    passage_range: list[float] = _vec((0.5, 0.65))
    tremor_amplitude: float = 1.5e-4
    tremor_band: list[float] = _vec((8.0, 12.0))
    noise_std: float = 3e-5
    hold: list[float] = _vec((0.2, 0.3))
    balanced: bool = True
    rate: float = paper.RATE_HZ


@dataclass
class FileDemos:
    """Demonstrations from files (:func:`rcmskill.demos.load`): a file, a directory or a glob."""

    kind: str = "file"
    path: str = MISSING
    n_samples: int = paper.N_SAMPLES


@dataclass
class DMPConfig:
    """The DMP of eq. (1) (:class:`rcmskill.dmp.DMP`); ``k_v`` null means sqrt(2 k_p)."""

    n_basis: int = 30
    width: float = 2.0
    alpha_s: float = paper.ALPHA_S
    k_p: float = paper.K_P
    k_v: float | None = None
    dt: float = 1.0
    scaling: str = "none"
    scale_floor: float = 0.01


@dataclass
class GMMConfig:
    """EM and GMR (:func:`rcmskill.skill.learn_skill`)."""

    n_components: int = paper.N_GMM
    tol: float = 1e-4
    max_iter: int = 500
    reg_covar: float = 1e-6
    init: str = "time"
    covariance: str = "paper"


@dataclass
class OriginalTask:
    """PI2 on the original RCM (Fig. 6, :func:`rcmskill.tasks.original_rcm`)."""

    n_updates: int = 600
    n_rollouts: int = 10
    lam: float = paper.LAMBDA
    noise: float = 0.003
    noise_decay: float = 0.995
    learn_goal: bool = True
    goal_noise: float = 3e-4
    disturbance: float = 0.005
    goal_disturbance: float = 0.005
    terminal_weight: float = 1e9
    snapshots: list[int] = field(default_factory=lambda: [0, 10, 30, 100, -1])


@dataclass
class NewTask:
    """PI2 on the new RCM (Figs. 7-9, :func:`rcmskill.tasks.new_rcm`).

    More rollouts and a lower ``lam`` than the original task: each update then averages many
    rollouts instead of copying the best one, so the exploration of the early basis functions,
    which the via point's cost does not judge, averages out instead of random-walking (README).
    """

    n_updates: int = 600
    n_rollouts: int = 40
    lam: float = 3.0
    noise: float = 0.02
    noise_decay: float = 0.993
    learn_goal: bool = False
    goal_noise: float = 3e-4
    rcm_cost: str = "via"
    line: str = "via_rcm"
    terminal_weight: float = 1e10
    compare_per_step: bool = True
    snapshots: list[int] = field(default_factory=lambda: [0, 10, 30, 100, -1])


@dataclass
class PI2Config:
    """Settings shared by both tasks, then each task's own."""

    control_weight: float = 1.0
    n_reuse: int = 0
    eta1: float = paper.ETA[0]
    eta2: float = paper.ETA[1]
    eta3: float = paper.ETA[2]
    sample_time: float = 1.0 / paper.RATE_HZ
    original: OriginalTask = field(default_factory=OriginalTask)
    new: NewTask = field(default_factory=NewTask)


@dataclass
class RobotConfig:
    """The robot of Figs. 10-11 (:mod:`rcmskill.robot`).

    The learned path's samples are played at ``rate`` Hz, ``substeps`` physics steps
    each, the joint set points moving linearly between samples; ``frames`` evenly spaced
    samples make the GIF, played at ``fps``; images are ``image`` = [width, height]
    pixels.
    """

    name: str = "lwr4plus"
    tool_length: float = 0.25
    tool_diameter: float = 0.006
    reach: float = paper.REACH
    rate: float = 50.0
    substeps: int = 20
    frames: int = 60
    fps: float = 10.0  # GIF frame times are in 10 ms units
    image: list[int] = field(default_factory=lambda: [480, 360])


@dataclass
class RCMConfig:
    original: list[float] = _vec(paper.P_RCM)
    new: list[float] = _vec(paper.P_RCM_NEW)


@dataclass
class ReproductionConfig:
    """Fig. 3: ``n`` reproductions of eq. (2) from random starts, attractor stiffness ``k_p``
    (``K_k^p`` per sample^2; the paper gives none: 1e-3 joins the regression in ~150 samples)."""

    n: int = 20
    k_p: float = 1e-3


@dataclass
class PathsConfig:
    """``results``: where the run writes (relative to the launch directory, or in
    multirun to each job's folder); ``notebooks``: null for the project's own."""

    results: str = "results"
    notebooks: str | None = None


@dataclass
class Config:
    """The root config of ``python -m rcmskill.reproduce``."""

    demos: Any = MISSING
    dmp: DMPConfig = MISSING
    gmm: GMMConfig = MISSING
    pi2: PI2Config = MISSING
    robot: RobotConfig = MISSING
    paths: PathsConfig = MISSING
    profile: str = "paper"
    seed: int = 0
    rcm: RCMConfig = field(default_factory=RCMConfig)
    goal: list[float] = _vec(paper.default_goal())
    start: list[float] | None = None
    reproduction: ReproductionConfig = field(default_factory=ReproductionConfig)
    notebooks: list[str] = field(default_factory=lambda: list(NOTEBOOKS))
    jobs: int = 2


def register() -> None:
    """Store the schemas: ``config_schema`` and ``<group>/<name>_schema``."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    cs.store(group="demos", name="synthetic_schema", node=SyntheticDemos)
    cs.store(group="demos", name="file_schema", node=FileDemos)
    cs.store(group="dmp", name="dmp_schema", node=DMPConfig)
    cs.store(group="gmm", name="gmm_schema", node=GMMConfig)
    cs.store(group="pi2", name="pi2_schema", node=PI2Config)
    cs.store(group="robot", name="robot_schema", node=RobotConfig)
    cs.store(group="paths", name="paths_schema", node=PathsConfig)
