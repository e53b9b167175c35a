"""``docs/keys.md``'s table: every key of the config, its default and its meaning.

Generated from the schema (:class:`rcmskill.pipeline.config.Config`) and the numpydoc
``Attributes`` sections of the settings classes that own the keys, so the table cannot drift
from the code (``python -m rcmskill.summarize --readme`` renders it; a test fails when stale).
"""

from __future__ import annotations

import dataclasses
import enum
import re

__all__ = ["attributes", "rows", "table"]


def attributes(cls) -> dict[str, str]:
    """The ``Attributes`` section of a class's docstring (and its bases'): name -> text."""
    out: dict[str, str] = {}
    for base in reversed(cls.__mro__):
        doc = base.__dict__.get("__doc__") or ""
        if "Attributes\n" not in doc:
            continue
        lines = doc.split("Attributes\n", 1)[1].splitlines()[1:]  # past the underline
        indent, name = None, None
        for line in lines:
            if not line.strip():
                continue
            depth = len(line) - len(line.lstrip())
            indent = depth if indent is None else indent
            if depth < indent:
                break
            if depth == indent:
                names = line.split(":", 1)[0]
                name = [n.strip() for n in names.split(",")]
                for n in name:
                    out[n] = ""
            elif name:
                for n in name:
                    out[n] = (out[n] + " " + line.strip()).strip()
    return out


def _shown(value) -> str:
    if isinstance(value, enum.Enum):
        return f"`{value.value}`"
    if isinstance(value, list):
        return (
            "`[" + ", ".join(str(v.value if isinstance(v, enum.Enum) else v) for v in value) + "]`"
        )
    if value is None:
        return "`null`"
    if value == "???":  # omegaconf's MISSING: a key the choice needs set
        return "required"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    return f"`{value}`"


def rows(cfg=None, prefix: str = "") -> list[tuple[str, str, str, str]]:
    """(key, default, meaning, owner) of every leaf of the config, in the schema's order."""
    from ..pipeline.config import Config

    cfg = Config() if cfg is None else cfg
    docs = attributes(type(cfg))
    out = []
    for f in dataclasses.fields(cfg):
        value = getattr(cfg, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value):
            out += rows(value, f"{key}.")
        else:
            meaning = re.sub(r"\s+", " ", docs.get(f.name, ""))
            out.append((key, _shown(value), meaning, type(cfg).__name__))
    return out


def table() -> str:
    """The Markdown table of every key: the default choice of each group's, then the keys of
    its other choices (``demos=file``'s ``demos.path``, ``learner=pibb``'s ...)."""
    from ..pipeline.config import GROUPS, Config

    everyone = [(key, "", *rest) for key, *rest in rows()]
    defaults = Config()
    for group, options in GROUPS.items():
        for choice, cls in options.items():
            if cls is not type(getattr(defaults, group)):
                tag = f" (`{group}={choice}`)"
                everyone += [(key, tag, *rest) for key, *rest in rows(cls(), f"{group}.")]
    lines = ["| key | default | meaning (class) |", "| --- | --- | --- |"]
    for key, choice, default, meaning, owner in everyone:
        text = meaning.replace("|", "\\|") or "-"
        lines.append(f"| `{key}`{choice} | {default} | {text} (`{owner}`) |")
    return "\n".join(lines)
