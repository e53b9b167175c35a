"""The Hydra schema, composed from the settings of the science and of the experiments.

Every default has one home: the settings dataclass of the class that uses it (:class:`DMPSettings`
of the DMP, :class:`SkillSettings` of the skill's GMM, each task's and each learner's, the robot's,
the phantom's; the experiments' own: Fig. 3's reproductions, Fig. 12's comparison, Fig. 13's map,
the claims' thresholds). :class:`Config` only arranges them into sections, and adds what says
how to run (``notebooks``, ``jobs``, ``paths``, ``log_level``, ``allow_failed_claims``). The YAML
files under ``conf/`` hold no values: each group file names its schema, ``conf/config.yaml``
lists the groups, and only the ``quick`` profile overrides a few budgets for CI.

Every field carries its rule (:mod:`rcmskill.core._settings`): :func:`check` names the first key
that breaks one; an Enum field refuses an unknown choice when the config is composed.

:func:`compose` applies Hydra overrides (``["seed=3", "profile=quick"]``); :func:`from_plain`
rebuilds the typed config from a ``config.yaml``. This module imports Hydra only where it
composes.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core._settings import Rule, check, integer, optional, point, setting
from ..core.dmp import DMPSettings
from ..core.paper import GOAL, P_RCM, P_RCM_NEW
from ..core.skill import SkillSettings
from ..demos import FileDemos, SyntheticDemos
from ..experiments import EXPERIMENTS, NOTEBOOKS
from ..experiments.claims import ClaimsSettings
from ..experiments.demonstrations import ReproductionSettings
from ..experiments.learners import ComparisonSettings
from ..experiments.pi2_new_rcm import NewTaskRun
from ..experiments.rcm_map import MapSettings
from ..learning import LEARNERS, CMAESSettings, PI2CMASettings, PIBBSettings
from ..learning.tasks import CostSettings, OriginalTask
from ..sim.phantom import PhantomSettings
from ..sim.robot.execution import RobotSettings

__all__ = [
    "GROUPS",
    "Config",
    "Experiment",
    "LogLevel",
    "compose",
    "conf_dir",
    "from_plain",
    "register",
    "to_plain",
    "to_yaml",
]

#: An experiment's name (the choices of ``notebooks``).
Experiment = enum.StrEnum("Experiment", {name: name for name in EXPERIMENTS})


class LogLevel(enum.StrEnum):
    """What the terminal shows: progress, failures and missed claims, or the libraries' own
    messages too."""

    warning = "warning"
    info = "info"
    debug = "debug"


# -- the options of the two groups whose choice decides the schema ------------------------------
@dataclass
class SyntheticDemosConfig(SyntheticDemos):
    """``demos=synthetic``: the synthetic demonstrator's settings.

    Attributes
    ----------
    kind : str
        The group's option: ``synthetic`` or ``file`` (``demos=file``).
    """

    kind: str = "synthetic"


@dataclass
class FileDemosConfig(FileDemos):
    """``demos=file``: demonstrations from ``demos.path``.

    Attributes
    ----------
    kind : str
        The group's option.
    """

    kind: str = "file"


@dataclass
class PI2LearnerConfig:
    """``learner=pi2``: the paper's PI2, whose settings are each task's own.

    Attributes
    ----------
    name : str
        The learner of the tasks (notebooks 04-06): ``pi2`` (with ``pi2.original``'s and
        ``pi2.new``'s settings), ``pibb``, ``pi2_cma`` or ``cma_es`` (``learner=pibb``: the
        settings under ``learner``).
    """

    name: str = "pi2"


def _learner_option(cls: type) -> type:
    """``learner=<name>``: the learner's settings class with its ``name`` (the group's
    option), defined here so that the learner's own class needs none."""
    name = LEARNERS_BY_SETTINGS[cls]
    option = dataclasses.make_dataclass(
        f"{cls.__name__.removesuffix('Settings')}Config",
        [("name", str, dataclasses.field(default=name))],
        bases=(cls,),
        namespace={
            "__doc__": f"``learner={name}``: :class:`{cls.__name__}`.",
            "__module__": __name__,
        },
    )
    return option


LEARNERS_BY_SETTINGS = {cls.Settings: name for name, cls in LEARNERS.items() if name != "pi2"}
PIBBConfig, PI2CMAConfig, CMAESConfig = (
    _learner_option(cls) for cls in (PIBBSettings, PI2CMASettings, CMAESSettings)
)


# -- sections made of several science settings ---------------------------------------------------
@dataclass
class PI2Config(CostSettings):
    """``pi2``: the cost weights of sec. IV.B (:class:`~rcmskill.learning.tasks.CostSettings`)
    and each task's settings: ``original`` (Fig. 6) and ``new`` (Figs. 7-9, with Fig. 9's
    comparison)."""

    original: OriginalTask = field(default_factory=OriginalTask)
    new: NewTaskRun = field(default_factory=NewTaskRun)


@dataclass
class RCMConfig:
    """The remote centres of motion.

    Attributes
    ----------
    original : [float, float, float] or None
        P_RCM, the demonstrated incision, m (null: estimated from the demonstrations,
        ``demos=file`` only).
    new : [float, float, float]
        P_RCM_new, the port to learn, m; on the phantom's upper wall.
    """

    original: list[float] | None = setting(factory=lambda: list(P_RCM), rule=optional(point()))
    new: list[float] = setting(factory=lambda: list(P_RCM_NEW), rule=point())


@dataclass
class PathsConfig:
    """Where a run writes, and the notebooks it runs.

    Attributes
    ----------
    results : str
        The results folder (relative to the launch directory, or in a multirun to each job's
        folder).
    notebooks : str or None
        A folder of notebooks; null: the project's own.
    """

    results: str = "results"
    notebooks: str | None = None


def _distinct_names(v) -> bool:
    return len(v) >= 1 and len(set(v)) == len(v)


@dataclass
class Config:
    """The root config of ``python -m rcmskill.reproduce`` and ``python -m rcmskill.run``.

    Attributes
    ----------
    profile : str
        ``paper`` or ``quick`` (CI-sized budgets).
    seed : int
        Seeds every draw, one generator per purpose (:func:`rcmskill.experiments.seeds`).
    goal : [float, float, float] or None
        The target inside the cavity, m (8 cm below P_RCM; it stays when the port moves; null:
        the demonstrations' mean end, ``demos=file`` only).
    start : [float, float, float] or None
        The start of the learning tasks, m (null: the demonstrations' mean start).
    notebooks : list of Experiment
        The notebooks (experiments) to run.
    jobs : int
        Notebooks run at a time.
    log_level : LogLevel
        ``warning`` keeps the terminal to progress, failures and missed claims; ``info`` and
        ``debug`` show the kernels' and PyBullet's own messages.
    allow_failed_claims : bool
        Exit 0 when a claim is missed (3 otherwise; the results are written either way).
    """

    demos: Any = "???"
    dmp: DMPSettings = field(default_factory=DMPSettings)
    gmm: SkillSettings = field(default_factory=SkillSettings)
    pi2: PI2Config = field(default_factory=PI2Config)
    robot: RobotSettings = field(default_factory=RobotSettings)
    phantom: PhantomSettings = field(default_factory=PhantomSettings)
    paths: PathsConfig = field(default_factory=PathsConfig)
    claims: ClaimsSettings = field(default_factory=ClaimsSettings)
    profile: str = "paper"
    seed: int = setting(0, rule=integer(0, 2**63 - 1))
    rcm: RCMConfig = field(default_factory=RCMConfig)
    goal: list[float] | None = setting(factory=lambda: list(GOAL), rule=optional(point()))
    start: list[float] | None = setting(None, rule=optional(point()))
    reproduction: ReproductionSettings = field(default_factory=ReproductionSettings)
    learner: Any = "???"
    learners: ComparisonSettings = field(default_factory=ComparisonSettings)
    rcm_map: MapSettings = field(default_factory=MapSettings)
    notebooks: list[Experiment] = setting(
        factory=lambda: [Experiment(n) for n in NOTEBOOKS],
        rule=Rule(_distinct_names, "a non-empty list of experiments, none twice"),
    )
    jobs: int = setting(2, rule=integer(1, 256))
    log_level: LogLevel = LogLevel.warning
    allow_failed_claims: bool = False

    def __post_init__(self):
        # the schema leaves ``demos`` and ``learner`` open (Hydra's groups choose their
        # schemas); in Python the defaults are the synthetic demonstrator and the paper's PI2
        if isinstance(self.demos, str) and self.demos == "???":
            self.demos = SyntheticDemosConfig()
        if isinstance(self.learner, str) and self.learner == "???":
            self.learner = PI2LearnerConfig()


#: The groups whose option is a schema of its own: group -> {option: schema}.
GROUPS = {
    "demos": {"synthetic": SyntheticDemosConfig, "file": FileDemosConfig},
    "learner": {
        "pi2": PI2LearnerConfig,
        **{option.name: option for option in (PIBBConfig, PI2CMAConfig, CMAESConfig)},
    },
}
#: The sections chosen as a group with one option (``default``; ``robot`` has two).
_SECTIONS = {
    f.name: f.default_factory
    for f in dataclasses.fields(Config)
    if f.name in ("dmp", "gmm", "pi2", "robot", "phantom", "paths", "claims", "learners", "rcm_map")
}


def conf_dir() -> Path:
    """The folder of the YAML configs: the checkout's ``conf/``, or the copy in the package."""
    here = Path(__file__).resolve().parents[1]
    checkout = here.parents[1] / "conf"
    if (checkout / "config.yaml").is_file():
        return checkout
    return here / "_project" / "conf"


def register() -> None:
    """Store the schemas in Hydra's ConfigStore (``config_schema``, ``<group>/<name>_schema``)
    and the help of the app (:func:`help_text`)."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    for group, options in GROUPS.items():
        for name, node in options.items():
            cs.store(group=group, name=f"{name}_schema", node=node)
    for group, node in _SECTIONS.items():
        cs.store(group=group, name=f"{group}_schema", node=node)
    from .help import help_node

    cs.store(group="hydra/help", name="rcmskill", node=help_node(conf_dir()))


def _node(cfg):
    """An OmegaConf node of a config (or a section); of a notebook's restricted config
    (:func:`rcmskill.experiments.restrict`), only the sections it was handed."""
    from omegaconf import OmegaConf

    from ..experiments import Undeclared

    if not dataclasses.is_dataclass(cfg):
        return cfg
    hidden = [
        f.name for f in dataclasses.fields(cfg) if isinstance(getattr(cfg, f.name), Undeclared)
    ]
    if not hidden:
        return OmegaConf.structured(cfg)
    kept = {
        f.name: _node(getattr(cfg, f.name))
        if dataclasses.is_dataclass(getattr(cfg, f.name))
        else getattr(cfg, f.name)
        for f in dataclasses.fields(cfg)
        if f.name not in hidden
    }
    return OmegaConf.create(kept)


def to_plain(cfg) -> dict:
    """The config as plain dicts, lists and strings (a dataclass or an OmegaConf node)."""
    from omegaconf import OmegaConf

    return OmegaConf.to_container(_node(cfg), resolve=True, enum_to_str=True)


def to_yaml(cfg) -> str:
    """The config as YAML (keys in the schema's order; of a restricted config, its sections)."""
    from omegaconf import OmegaConf

    return OmegaConf.to_yaml(_node(cfg))


def typed_config(node) -> Config:
    """The typed config of a composed node; a key the schema does not have is refused (Hydra
    lets ``+key=value`` add one, and the dataclass would drop it without a word)."""
    from omegaconf import OmegaConf

    typed = OmegaConf.to_object(node)
    extra = unknown_keys(OmegaConf.to_container(node, resolve=False), typed)
    if extra:
        key, near = extra[0]
        hint = f"; did you mean {near}?" if near else ""
        raise ValueError(
            f"{key} is not a setting of the config{hint} (every key: docs/keys.md, or --cfg job)"
        )
    return typed


def unknown_keys(plain: dict, obj, prefix: str = "") -> list[tuple[str, str | None]]:
    """Keys of ``plain`` (nested dicts) that the dataclass ``obj`` has no field for, each with
    the nearest existing key (or None): ``[("pi2.new.n_rolouts", "pi2.new.n_rollouts")]``."""
    import difflib

    names = [f.name for f in dataclasses.fields(obj)]
    out: list[tuple[str, str | None]] = []
    for key, value in plain.items():
        if key not in names:
            near = difflib.get_close_matches(str(key), names, n=1)
            out.append((f"{prefix}{key}", f"{prefix}{near[0]}" if near else None))
        elif isinstance(value, dict) and dataclasses.is_dataclass(getattr(obj, key)):
            out += unknown_keys(value, getattr(obj, key), f"{prefix}{key}.")
    return out


def compose(overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """The composed config with Hydra ``overrides`` (e.g. ``["seed=3", "profile=quick"]``).

    Returns
    -------
    Config
        Typed: every section is its dataclass. Not yet checked (:func:`check`).
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    register()
    if GlobalHydra.instance().is_initialized():
        GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        node = hydra_compose("config", overrides=list(overrides))
    return typed_config(node)


def from_plain(plain: dict) -> Config:
    """The typed config from plain top-level sections (a ``config.yaml`` read back).

    Sections not given keep their defaults; each given one is merged into its schema, so a
    misspelt or ill-typed key raises, naming it.
    """
    from omegaconf import OmegaConf

    base = OmegaConf.structured(Config)
    for group, key in (("learner", "name"), ("demos", "kind")):
        section = plain.get(group) or {}
        if isinstance(section, dict):
            options = GROUPS[group]
            choice = section.get(key, next(iter(options)))
            if choice not in options:
                raise ValueError(f"{group}.{key} must be one of {list(options)}, got {choice!r}")
            base[group] = OmegaConf.structured(options[choice])
    unknown = sorted(set(plain) - {f.name for f in dataclasses.fields(Config)})
    if unknown:
        raise ValueError(f"unknown config section(s) {unknown}")
    return typed_config(OmegaConf.merge(base, dict(plain)))


def check_settings(cfg: Config) -> Config:
    """Every field of the config against its rule, each error naming its key."""
    return check(cfg)
