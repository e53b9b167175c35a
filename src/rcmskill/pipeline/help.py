"""``--help`` of the app, generated from the config groups under ``conf/`` and the schema.

The groups a user chooses are the folders of ``conf/`` with their options (the files in them;
the ``*_schema`` entries of the ConfigStore are internal and not shown); the keys are the
schema's top-level fields, the sections those that hold settings. Nothing is typed by hand, so
a new group, option or section appears in the help by itself.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

__all__ = ["groups", "help_node", "keys"]

#: Hydra's own groups a user chooses for sweeps (its launchers).
_LAUNCHERS = "hydra/launcher: basic, joblib, submitit_local, submitit_slurm   (for -m sweeps)"


def groups(conf: Path) -> dict[str, list[str]]:
    """The config groups under ``conf`` and their options, e.g. ``{"robot": ["iiwa", ...]}``."""
    out = {}
    for folder in sorted(p for p in Path(conf).iterdir() if p.is_dir() and p.name != "hydra"):
        options = sorted(f.stem for f in folder.glob("*.yaml"))
        if options:
            out[folder.name] = options
    return out


def keys() -> tuple[list[str], list[str]]:
    """The schema's top-level keys: (plain values, sections of settings)."""
    from .config import Config

    values, sections = [], []
    cfg = Config()
    for f in dataclasses.fields(Config):
        value = getattr(cfg, f.name)
        (sections if dataclasses.is_dataclass(value) else values).append(f.name)
    return values, sections


def help_node(conf: Path) -> dict:
    """Hydra's ``hydra/help`` config of the app."""
    chosen = groups(conf)
    values, sections = keys()
    width = max(len(g) for g in chosen) + 2
    lines = [f"    {g + ':':<{width}} {', '.join(o)}" for g, o in chosen.items()]
    lines.append(f"    {_LAUNCHERS}")
    template = "\n".join(
        [
            "${hydra.help.header}",
            "Groups you choose (group=option):",
            *lines,
            "",
            "Top-level keys: " + ", ".join(values),
            "Sections (section.key=value): " + ", ".join(sections),
            "",
            "The composed config:",
            "$CONFIG",
            "${hydra.help.footer}",
        ]
    )
    return {
        "app_name": "rcmskill",
        "header": (
            "${hydra.help.app_name}: the paper's figures from one command.\n"
            "python -m rcmskill.reproduce [key=value ...]      runs the notebooks (papermill)\n"
            "python -m rcmskill.run NAME [key=value ...]       runs experiments without a kernel\n"
        ),
        "footer": (
            "Examples:\n"
            "  python -m rcmskill.reproduce profile=quick\n"
            "  python -m rcmskill.reproduce notebooks=[pi2_new_rcm] seed=3\n"
            "  python -m rcmskill.run pi2_new_rcm -m seed='range(100,116)' hydra/launcher=joblib\n"
            "Every key, its default and its meaning: docs/keys.md, or --cfg job.\n"
        ),
        "template": template,
    }
