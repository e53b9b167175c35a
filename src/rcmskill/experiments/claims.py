"""The paper's claims as checks on measured metrics.

Each notebook states its claims as :class:`Claim` objects (a metric, a comparison and a
threshold from the ``claims`` config section) and checks them against the metrics it measured.
A miss is recorded, not hidden: ``metrics.json`` holds every claim with its value and verdict,
the app prints one line per failed claim and exits non-zero unless ``allow_failed_claims``.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

from ..core._settings import positive, setting

__all__ = ["Claim", "ClaimsSettings", "check", "failed"]


@dataclass
class ClaimsSettings:
    """Thresholds of the claims the experiments check, the ``claims`` section's defaults.

    Attributes
    ----------
    passage_mm : float
        A learned path's closest approach to its RCM, mm.
    goal_mm : float
        A learned path's end from the goal, mm.
    reference_rms_mm : float
        Fig. 6's final path from the demonstrated one, mm ("the samples converge to the
        original trajectory"): the RMS over the movement of each sample's distance to the
        demonstrated path as a curve (``reference_spatial_rms_mm``, what the figure shows).
    tip_rms_mm : float
        The robot's tip tracking, RMS, mm.
    shaft_rcm_mm : float
        The shaft's largest distance from the RCM while inserted, mm.
    """

    passage_mm: float = setting(1.0, rule=positive)
    goal_mm: float = setting(1.0, rule=positive)
    reference_rms_mm: float = setting(1.0, rule=positive)
    tip_rms_mm: float = setting(1.0, rule=positive)
    shaft_rcm_mm: float = setting(1.0, rule=positive)


_OPS = {"<=": operator.le, ">=": operator.ge, "<": operator.lt, ">": operator.gt, "==": operator.eq}


@dataclass(frozen=True)
class Claim:
    """A claim: ``metric op threshold`` (a missing or NaN metric fails).

    Attributes
    ----------
    name : str
        Short key, e.g. ``passage``.
    text : str
        What the paper claims, in words.
    metric : str
        The metric's key in the notebook's metrics.
    op : {"<=", ">=", "<", ">", "=="}
    threshold : float
    """

    name: str
    text: str
    metric: str
    op: str
    threshold: float

    def __post_init__(self):
        if self.op not in _OPS:
            raise ValueError(
                f"Claim {self.name}: op must be one of {sorted(_OPS)}, got {self.op!r}"
            )

    def check(self, metrics: dict) -> dict:
        """The verdict as plain values: ``metric``, ``value``, ``op``, ``threshold``, ``passed``."""
        value = metrics.get(self.metric)
        ok = value is not None and not (isinstance(value, float) and math.isnan(value))
        passed = bool(ok and _OPS[self.op](value, self.threshold))
        return {
            "text": self.text,
            "metric": self.metric,
            "value": value,
            "op": self.op,
            "threshold": self.threshold,
            "passed": passed,
        }


def check(claims, metrics: dict) -> dict[str, dict]:
    """Every claim's verdict, by name."""
    return {c.name: c.check(metrics) for c in claims}


def failed(metrics_json: dict) -> list[str]:
    """One line per failed claim in a whole ``metrics.json``: ``notebook: name: value op thr``."""
    lines = []
    for notebook, entry in sorted(metrics_json.items()):
        for name, c in sorted((entry.get("claims") or {}).items()):
            if not c["passed"]:
                value = c["value"]
                shown = (
                    "no value"
                    if value is None
                    else f"{value:.4g}"
                    if isinstance(value, float)
                    else str(value)
                )
                lines.append(
                    f"{notebook}: claim {name!r} failed: {c['metric']} = {shown}, needs "
                    f"{c['op']} {c['threshold']:g} ({c['text']})"
                )
    return lines
