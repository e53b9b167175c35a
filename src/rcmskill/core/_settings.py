"""Settings dataclasses whose fields carry their own rule, checked at the boundary.

Every science class of the project keeps its defaults in one settings dataclass (``DMPSettings``,
``GMMSettings``, each task's and each learner's, the robot's, the phantom's). A field is declared
with :func:`setting`, which records what a valid value is; :func:`check` validates a whole
settings object (and the settings nested in it), and names the first field that breaks its rule
by its full key (``dmp.alpha_s``, ``learners.pibb.h``). The Hydra schema of the pipeline is
composed from these classes, so a value from the command line meets the same rule as one passed
in Python.

A rule is a predicate and the words of the requirement (``positive``: ``"finite and > 0"``). An
``Enum`` field needs no rule: a string is converted to the member of that value, and an unknown
one is refused with the choices.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import numbers
import typing
from collections.abc import Callable
from dataclasses import MISSING, dataclass
from functools import cache
from typing import Any

__all__ = [
    "Rule",
    "check",
    "check_value",
    "choice",
    "finite",
    "fraction",
    "integer",
    "nonnegative",
    "point",
    "positive",
    "setting",
]


@dataclass(frozen=True)
class Rule:
    """What a valid value is: ``ok(value)`` is true; ``need`` says it in words."""

    ok: Callable[[Any], bool]
    need: str

    def holds(self, value) -> bool:
        try:
            return bool(self.ok(value))
        except (TypeError, ValueError, OverflowError):
            return False

    def __and__(self, other: Rule) -> Rule:
        return Rule(lambda v: self.holds(v) and other.holds(v), f"{self.need} and {other.need}")


def _real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def _int(v) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


#: A finite real number.
finite = Rule(_real, "a finite number")
#: A finite real number > 0.
positive = Rule(lambda v: _real(v) and v > 0, "finite and > 0")
#: A finite real number >= 0.
nonnegative = Rule(lambda v: _real(v) and v >= 0, "finite and >= 0")
#: A number in (0, 1].
fraction = Rule(lambda v: _real(v) and 0 < v <= 1, "in (0, 1]")


def integer(lo: int | None = None, hi: int | None = None) -> Rule:
    """An integer within ``[lo, hi]`` (either end open when None)."""
    if lo is not None and hi is not None:
        need = f"an integer in [{lo}, {hi}]"
    elif lo is not None:
        need = f"an integer >= {lo}"
    elif hi is not None:
        need = f"an integer <= {hi}"
    else:
        need = "an integer"
    return Rule(lambda v: _int(v) and (lo is None or v >= lo) and (hi is None or v <= hi), need)


def between(lo: float, hi: float, *, open_lo: bool = False, open_hi: bool = False) -> Rule:
    """A finite number between ``lo`` and ``hi`` (ends closed unless ``open_*``)."""
    left, right = "(" if open_lo else "[", ")" if open_hi else "]"

    def ok(v):
        return _real(v) and (v > lo if open_lo else v >= lo) and (v < hi if open_hi else v <= hi)

    return Rule(ok, f"in {left}{lo}, {hi}{right}")


def choice(*values) -> Rule:
    """One of ``values``."""
    return Rule(lambda v: v in values, f"one of {list(values)}")


def point(n: int = 3) -> Rule:
    """A list of ``n`` finite numbers (a point in metres)."""
    return Rule(
        lambda v: not isinstance(v, str | bytes) and len(v) == n and all(_real(x) for x in v),
        f"a list of {n} finite numbers",
    )


def optional(rule: Rule) -> Rule:
    """None, or what ``rule`` says."""
    return Rule(lambda v: v is None or rule.holds(v), f"null or {rule.need}")


def setting(default=MISSING, *, factory=MISSING, rule: Rule | None = None) -> Any:
    """A dataclass field with a default (or a ``factory`` for lists) and its :class:`Rule`."""
    metadata = {"rule": rule} if rule is not None else {}
    if factory is not MISSING:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


@cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def _enum_of(annotation) -> type[enum.Enum] | None:
    """The Enum class of an annotation ``E``, ``E | None`` or ``list[E]``."""
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return annotation
    for arg in typing.get_args(annotation):
        found = _enum_of(arg)
        if found is not None:
            return found
    return None


def _coerce(enum_cls: type[enum.Enum], value, key: str):
    if value is None or isinstance(value, enum_cls):
        return value
    if isinstance(value, list | tuple):
        return [_coerce(enum_cls, v, key) for v in value]
    try:
        return enum_cls(value)
    except ValueError:
        choices = [m.value for m in enum_cls]
        raise ValueError(f"{key}={value!r} is invalid: it must be one of {choices}") from None


def check_value(cls, name: str, value, key: str):
    """Check ``value`` for the field ``name`` of the settings class ``cls``; return it (an Enum
    field's string converted to its member). ``key`` names it in the message."""
    f = cls.__dataclass_fields__[name]
    hint = _hints(cls)[name]
    enum_cls = _enum_of(hint)
    if enum_cls is not None:
        value = _coerce(enum_cls, value, key)
    if hint is bool and not isinstance(value, bool):
        raise ValueError(f"{key}={value!r} is invalid: it must be true or false")
    rule = f.metadata.get("rule")
    if rule is not None and not rule.holds(value):
        raise ValueError(f"{key}={value!r} is invalid: it must be {rule.need}")
    return value


def check(settings, prefix: str = ""):
    """Validate a settings object and every settings object nested in it, in place.

    Parameters
    ----------
    settings : dataclass instance
    prefix : str
        The key of ``settings`` itself (``"dmp."``, ``"learners.pibb."``, or ``"DMP: "``),
        prepended to every field's name in a message.

    Returns
    -------
    settings
        The same object, Enum fields given as strings converted to their members.

    Raises
    ------
    ValueError
        ``"<prefix><field>=<value> is invalid: it must be <rule>"`` for the first field that
        breaks its rule.
    """
    cls = type(settings)
    for f in dataclasses.fields(settings):
        value = getattr(settings, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            check(value, f"{key}.")
            continue
        new = check_value(cls, f.name, value, key)
        if new is not value:
            object.__setattr__(settings, f.name, new)
    return settings


def defaults(cls) -> dict[str, Any]:
    """Every field's default of a settings class, by name (factories called)."""
    out = {}
    for f in dataclasses.fields(cls):
        if f.default is not MISSING:
            out[f.name] = f.default
        elif f.default_factory is not MISSING:
            out[f.name] = f.default_factory()
    return out
