"""One home for every default: the settings class of the science (or the experiment) that uses
it. The Hydra schema is composed from those classes; conf/ holds no values; the library's
signatures repeat no default of a settings class, or repeat it exactly."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import subprocess
import sys
from pathlib import Path

import nbformat
import papermill
import pytest
import yaml

import rcmskill
from rcmskill.core._settings import defaults as field_defaults
from rcmskill.experiments import INTERACTIVE, NOTEBOOKS
from rcmskill.pipeline import config
from rcmskill.pipeline.app import PARAMETERS
from rcmskill.pipeline.config import Config, compose
from rcmskill.pipeline.help import groups, help_node, keys

ROOT = Path(__file__).resolve().parents[1]
#: The layers whose classes hold the settings: the science, and the experiments' own.
SCIENCE = ("core", "demos", "learning", "sim")
#: What the config adds to a settings class: a group's discriminator, and how to run.
CONFIG_ONLY = {"kind", "name", "original", "new"}


def _home(cls) -> type:
    """The class outside :mod:`rcmskill.pipeline` that a config class extends (itself if none)."""
    for base in cls.__mro__:
        if dataclasses.is_dataclass(base) and not base.__module__.startswith("rcmskill.pipeline"):
            return base
    return cls


def _sections(obj, prefix=""):
    """Every settings object in the config tree: (key, object)."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            yield prefix + f.name, value
            yield from _sections(value, prefix + f.name + ".")


def _config_classes():
    return [
        (name, obj)
        for name, obj in vars(config).items()
        if inspect.isclass(obj)
        and dataclasses.is_dataclass(obj)
        and obj.__module__ == config.__name__
    ]


def test_the_composed_config_takes_every_value_from_the_classes_that_use_it():
    """Each section is an instance of its science or experiment class, every leaf of the
    composed config is that class's own default, and the config classes add nothing but a
    group's discriminator (``kind``, ``name``) or the sections they arrange."""
    composed = compose()
    assert composed == Config()
    homes = {}
    for key, section in _sections(composed):
        home = _home(type(section))
        if home.__module__.startswith("rcmskill.pipeline"):
            assert key in ("rcm", "paths", "learner"), key  # the pipeline's own sections
            continue
        assert home.__module__.split(".")[1] in (*SCIENCE, "experiments"), (key, home)
        homes[key] = home
        own = field_defaults(home)
        for f in dataclasses.fields(home):
            value = getattr(section, f.name)
            if not dataclasses.is_dataclass(value):
                assert value == own[f.name], f"{key}.{f.name}"
    assert {
        "dmp": "DMPSettings",
        "gmm": "SkillSettings",
        "pi2": "CostSettings",
        "pi2.original": "OriginalTask",
        "pi2.new": "NewTaskRun",
        "robot": "RobotSettings",
        "phantom": "PhantomSettings",
        "claims": "ClaimsSettings",
        "reproduction": "ReproductionSettings",
        "learners": "ComparisonSettings",
        "learners.pibb": "PIBBSettings",
        "rcm_map": "MapSettings",
        "demos": "SyntheticDemos",
    }.items() <= {k: v.__name__ for k, v in homes.items()}.items()
    for name, cls in _config_classes():
        home = _home(cls)
        if home is not cls:
            added = {f.name for f in dataclasses.fields(cls)} - {
                f.name for f in dataclasses.fields(home)
            }
            assert added <= CONFIG_ONLY, (name, added)


def _settings_defaults() -> dict[str, list]:
    """Every field default of every settings class of the science and the experiments."""
    out: dict[str, list] = {}
    for info in pkgutil.walk_packages(rcmskill.__path__, "rcmskill."):
        layer = info.name.split(".")[1]
        if layer not in (*SCIENCE, "experiments"):
            continue
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            if (
                inspect.isclass(obj)
                and dataclasses.is_dataclass(obj)
                and obj.__module__ == info.name
            ):
                if any(
                    "rule" in f.metadata for f in dataclasses.fields(obj)
                ) or obj.__name__.endswith("Settings"):
                    for k, v in field_defaults(obj).items():
                        out.setdefault(k, []).append(v)
    return out


#: Parameter names that mean something else where a function takes them (an IK tolerance is not
#: EM's ``tol``; a count; a label; a seed, 0 everywhere).
GENERIC = {"name", "n", "tol", "kind", "seed", "rng"}


def _public_callables(packages=SCIENCE):
    """Every public function and method of the science (the settings classes' own generated
    ``__init__``, which declares the defaults, left out)."""
    for info in pkgutil.walk_packages(rcmskill.__path__, "rcmskill."):
        if info.name.split(".")[1] not in packages:
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
                continue
            if inspect.isclass(obj):
                for attr, fn in vars(obj).items():
                    if inspect.isfunction(fn) and (attr == "__init__" or not attr.startswith("_")):
                        yield f"{info.name}.{name}.{attr}", fn
            elif inspect.isfunction(obj):
                yield f"{info.name}.{name}", obj


def _offenders(defaults) -> list[str]:
    found = []
    for where, fn in _public_callables():
        for p in inspect.signature(fn).parameters.values():
            if p.default is inspect.Parameter.empty or p.name not in defaults:
                continue
            if p.name in GENERIC or p.default is None or p.default in ((), [], {}):
                continue  # None: "the settings class's default"; empty: none
            if not any(p.default == d for d in defaults[p.name]):
                found.append(f"{where}({p.name}={p.default!r}) vs the settings' {defaults[p.name]}")
    return found


def test_a_signature_default_is_its_settings_default():
    """``DMP(alpha_s=...)``, ``fit_gmm(tol=...)``, ``GMR.predict(covariance=...)``: the library's
    defaults are read from the settings classes, so they cannot contradict them."""
    assert not _offenders(_settings_defaults())


def test_the_check_finds_a_contradicting_default(monkeypatch):
    """The test above can fail: a function that writes its own ``alpha_s`` is caught."""

    def make(alpha_s=0.5):
        return alpha_s

    make.__module__ = "rcmskill.core.dmp"
    import rcmskill.core.dmp

    monkeypatch.setattr(rcmskill.core.dmp, "make_phase", make, raising=False)
    assert any("make_phase(alpha_s=0.5)" in o for o in _offenders(_settings_defaults()))


@pytest.mark.slow
def test_the_library_runs_with_the_papers_defaults_and_no_config(demonstrations):
    """The science needs no config: its classes construct and run with their own defaults."""
    code = (
        "import sys\n"
        "from rcmskill import DMP, GMR, PI2, demos, learn_skill, new_problem\n"
        "X = demos.synthesize(seed=0)\n"
        "skill = learn_skill(X)\n"
        "dmp = DMP(n_basis=30, n_steps=1000)\n"
        "mean, cov = skill.forcing_gmr().predict(skill.time)\n"
        "assert isinstance(skill.forcing_gmr(), GMR) and mean.shape == (1000, 3)\n"
        "r = PI2(n_rollouts=10).run(new_problem(skill), budget=20, noise=0.02)\n"
        "assert len(r.cost) == 2\n"
        "assert not {'hydra', 'omegaconf', 'rcmskill.pipeline', 'rcmskill.experiments'} "
        "& set(sys.modules), sorted(m for m in sys.modules if 'hydra' in m or 'rcmskill.' in m)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)


def test_the_yaml_files_hold_no_values_of_their_own():
    """conf/ only chooses schemas and groups; only the quick profile and the iiwa override."""
    allowed = {
        "config.yaml": {"defaults", "hydra"},
        "profile/paper.yaml": {"profile"},
        "profile/quick.yaml": {"profile", "pi2", "learners", "rcm_map"},
        "robot/iiwa.yaml": {"defaults", "name"},
    }
    for path in sorted((ROOT / "conf").rglob("*.yaml")):
        rel = str(path.relative_to(ROOT / "conf"))
        keys_ = set(yaml.safe_load(path.read_text()) or {})
        assert keys_ <= allowed.get(rel, {"defaults"}), (rel, keys_)


@pytest.mark.parametrize("profile", ["paper", "quick"])
@pytest.mark.parametrize("robot", ["lwr4plus", "iiwa"])
@pytest.mark.parametrize("demos", ["synthetic", "file"])
def test_every_config_composes(profile, robot, demos):
    extra = ["demos.path=some/where.csv"] if demos == "file" else []
    cfg = compose([f"profile={profile}", f"robot={robot}", f"demos={demos}", *extra])
    assert cfg.profile == profile and cfg.robot.name == robot and cfg.demos.kind == demos
    assert cfg.notebooks == list(NOTEBOOKS)


def test_the_quick_profile_changes_only_the_learning_budgets():
    paper, quick = config.to_plain(compose()), config.to_plain(compose(["profile=quick"]))
    changed = {k for k in paper if paper[k] != quick[k]}
    assert changed == {"pi2", "profile", "learners", "rcm_map"}
    assert quick["pi2"]["new"]["n_updates"] < paper["pi2"]["new"]["n_updates"]


@pytest.mark.parametrize(
    "override", ["pi2.nosie=1", "dmp.n_basis=many", "rcm.orignal=[0,0,0]", "profile=fast"]
)
def test_a_misspelt_or_ill_typed_override_fails_naming_it(override):
    with pytest.raises(Exception, match=override.split("=")[0].split(".")[-1]):
        compose([override])


@pytest.mark.parametrize(
    "override, named, near",
    [
        ("+seeed=3", "seeed", "seed"),
        ("+pi2.new.n_rolouts=5", "pi2.new.n_rolouts", "pi2.new.n_rollouts"),
        ("+rcm_map.grid.x=1", None, None),  # into a list-valued key: Hydra refuses it itself
        ("+xyz.a=1", "xyz", None),
    ],
)
def test_a_key_added_with_plus_is_refused_not_dropped(override, named, near):
    """Hydra's own message for a misspelt key suggests ``+key=value``, which adds the key; the
    typed config would then drop it without a word and the run go on without the setting."""
    with pytest.raises(Exception) as e:
        compose([override, "learner=pibb"])
    if named is not None:
        assert f"{named} is not a setting" in str(e.value)
        assert (f"did you mean {near}?" in str(e.value)) == (near is not None)
    assert compose(["learner=pibb", "learner.n_rollouts=12"]).learner.n_rollouts == 12


def test_from_plain_merges_into_the_schema_and_refuses_unknown_keys():
    cfg = config.from_plain({"seed": 3, "demos": {"kind": "file", "path": "x.csv", "units": "mm"}})
    assert (
        cfg.seed == 3 and isinstance(cfg.demos, config.FileDemosConfig) and cfg.demos.units == "mm"
    )
    assert config.from_plain(config.to_plain(compose(["learner=pibb"]))) == compose(
        ["learner=pibb"]
    )
    with pytest.raises(Exception, match="nosie"):
        config.from_plain({"pi2": {"nosie": 1}})
    with pytest.raises(ValueError, match="unknown config section"):
        config.from_plain({"sede": 3})


@pytest.mark.parametrize("name", [*NOTEBOOKS, *INTERACTIVE])
def test_a_notebooks_parameters_are_what_the_app_injects(name):
    """No copy of the schema: the overrides (none: the paper profile), where to write, the cache
    and the progress; the notebook composes conf/ itself (the explore notebook too, which the
    app does not run)."""
    stems = {**NOTEBOOKS, **INTERACTIVE}
    path = ROOT / "notebooks" / f"{stems[name]}.ipynb"
    declared = papermill.inspect_notebook(str(path))
    assert list(declared) == list(PARAMETERS)
    nb = nbformat.read(path, as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    values: dict = {}
    exec(cell.source, {}, values)  # noqa: S102 - the notebook's own literal assignments
    assert values == {
        "overrides": [],
        "results_dir": f"../results/interactive/{stems[name]}",
        "cache_dir": None,
        "progress": "notebook",
    }
    assert len(cell.source.splitlines()) <= 8
    assert f'notebook.setup("{name}", overrides)' in "".join(c.source for c in nb.cells)


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=str)
def test_notebooks_are_committed_without_outputs_and_define_nothing(path):
    nb = nbformat.read(path, as_version=4)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None
            # the computations live in rcmskill, tested: no functions, classes or loops here
            for word in ("def ", "class ", "lambda", "for ", "while "):
                assert word not in cell.source, (path.name, word)


def test_help_names_every_group_option_and_section():
    """``--help`` is generated: every group of conf/ with its options, every key and section
    of the schema; no internal ``*_schema`` entry."""
    text = help_node(config.conf_dir())["template"]
    for group, options in groups(config.conf_dir()).items():
        assert f"{group}:" in text and ", ".join(options) in text, group
    values, sections = keys()
    assert {"learner", "learners", "rcm_map", "reproduction", "demos"} <= set(sections)
    for key in (*values, *sections):
        assert key in text, key
    assert "learner:" in text and "pibb" in text and "_schema" not in text
    assert set(values) | set(sections) == {f.name for f in dataclasses.fields(Config)}


@pytest.mark.slow
def test_the_readme_tables_come_from_the_results():
    """The README's claims, measurements, benchmark and timings are rendered from results/."""
    proc = subprocess.run(
        [sys.executable, "-m", "rcmskill.summarize", "--readme", "--check"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
