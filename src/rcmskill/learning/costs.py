"""Cost terms of PI2 (eqs. 11-12 and sec. IV.B), composable and vectorised over rollouts.

Every term maps a batch of rollouts (:class:`rcmskill.core.dmp.Rollout`, arrays of
shape (n_rollouts, n_steps, dim)) to a cost per rollout and time step, shape
(n_rollouts, n_steps); a terminal cost sits at the last step. PI2 sums the
terms, adds the control cost ``1/2 (omega + M_t eps)^T R (omega + M_t eps)``
(which needs the exploration noise, so it lives in :mod:`rcmskill.learning.pi2`) and
forms the cost-to-go ``S_i = sum_{t >= i} r_t``.

Sec. IV.B's immediate costs are

``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t||`` (original RCM) and
``r_t = eta_1 ||d_X|| + eta_2 ||Xdd_t|| + eta_3 ||X_t - P_RCM^new||`` (new RCM);

the eta_3 term is read as a via point charged once, at the closest approach
(:class:`ViaPoint`, the default), or literally at every step
(:class:`PointDistance`, an option).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.dmp import Rollout
from ..core.geometry import closest_approach, distance_to_segment, norm

__all__ = [
    "Acceleration",
    "Cost",
    "LineDistance",
    "PathDistance",
    "PointDistance",
    "TerminalGoal",
    "ViaPoint",
]


#: Memory order of the (n_rollouts, dim) differences at one step: C, a point per row.
#: ``einsum`` (in :func:`~rcmskill.core.geometry.norm`) adds the coordinates of a point in an
#: order that depends on the layout, and a rollout's arrays are laid out by axis; a C-order
#: difference keeps these norms, and the costs, independent of that layout.
_POINTS = "C"


def _point(value, name: str) -> np.ndarray:
    p = np.asarray(value, dtype=float)
    if p.ndim != 1 or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be a finite point of shape (dim,), got {value!r}")
    return p


@dataclass(frozen=True)
class _Term:
    weight: float

    def __post_init__(self):
        if not (np.isfinite(self.weight) and self.weight >= 0):
            raise ValueError(
                f"{type(self).__name__}: weight must be finite and >= 0, got {self.weight!r}"
            )

    def add_to(self, r: Rollout, total: np.ndarray) -> None:
        """Add this term's cost to ``total``, shape (n_rollouts, n_steps), in place.

        The same as ``total += self(r)``; a term charged at one step per rollout adds
        there only.
        """
        total += self(r)


@dataclass(frozen=True)
class LineDistance(_Term):
    """``eta_1 ||d_X||``: distance to the segment joining start and goal (sec. IV.B).

    With ``through`` the line is broken at that point (a sub-goal): the
    distance is to the nearer of the segments start-through and through-end.
    """

    start: np.ndarray = field(default=None)
    end: np.ndarray = field(default=None)
    through: np.ndarray | None = None

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "start", _point(self.start, "LineDistance.start"))
        object.__setattr__(self, "end", _point(self.end, "LineDistance.end"))
        if self.through is not None:
            object.__setattr__(self, "through", _point(self.through, "LineDistance.through"))

    def __call__(self, r: Rollout) -> np.ndarray:
        first_end = self.end if self.through is None else self.through
        d = distance_to_segment(r.X, self.start, first_end)  # this call's own array
        if self.through is not None:
            np.minimum(d, distance_to_segment(r.X, self.through, self.end), out=d)
        d *= self.weight
        return d


@dataclass(frozen=True)
class PathDistance(_Term):
    """Distance to a reference path at the same time step (an alternative to d_X).

    ``reference`` has shape (n_steps, dim).
    """

    reference: np.ndarray = field(default=None)

    def __call__(self, r: Rollout) -> np.ndarray:
        ref = np.asarray(self.reference, dtype=float)
        if ref.shape != r.X.shape[1:]:
            raise ValueError(f"PathDistance.reference has shape {ref.shape}, rollouts {r.X.shape}")
        return self.weight * norm(r.X - ref)


@dataclass(frozen=True)
class Acceleration(_Term):
    """``eta_2 ||Xdd_t||`` (sec. IV.B), with ``Xdd`` in m/s^2 of a nominal time base.

    ``sample_time`` (required) is the seconds one sample stands for: the rollouts'
    accelerations, in m/sample^2, are divided by its square, so that the paper's
    ``eta_2 = 1e3`` weighs an acceleration in m/s^2 (with ``sample_time=1`` the term is
    per sample^2 and some 1e6 times weaker). The paper gives no time base; the tasks'
    default, 1e-3, reads a movement of 1000 samples as 1 s. The synthetic demonstrations,
    recorded at 1 kHz, last 1.4-1.8 s before they are resampled to 1000 samples, so their
    physical accelerations are 2-3 times smaller than this reading's.
    """

    sample_time: float = field(default=None)

    def __post_init__(self):
        super().__post_init__()
        if self.sample_time is None or not self.sample_time > 0:
            raise ValueError(f"Acceleration.sample_time must be > 0, got {self.sample_time!r}")

    def __call__(self, r: Rollout) -> np.ndarray:
        a = norm(r.A)
        a *= self.weight / self.sample_time**2
        return a


@dataclass(frozen=True)
class ViaPoint(_Term):
    """``eta_3 ||X - P||`` charged once: at the closest approach, or at a fixed step.

    The default reading of the new-RCM term: the path must pass through the
    port, not stay at it. With ``step=None`` the distance is that of the
    polyline through the samples at its closest approach. ``charge`` says at
    which step it is booked: ``"end"`` (the default) with the terminal cost, so
    that the cost-to-go of every step carries it; ``"closest"`` at the step of
    closest approach, so that steps after it do not. The second leaves PI2
    without the via point's pull at every step after a rollout's closest
    approach, and a rollout that comes closest at its start then pulls the
    path away from the port (1 of 6 seeds failed that way, docs/method.md).
    """

    point: np.ndarray = field(default=None)
    step: int | None = None
    charge: str = "end"

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "point", _point(self.point, "ViaPoint.point"))
        if self.charge not in ("closest", "end"):
            raise ValueError(f"ViaPoint.charge must be 'closest' or 'end', got {self.charge!r}")

    def _charged(self, r: Rollout) -> tuple[np.ndarray, np.ndarray]:
        """The step at which each rollout is charged, and the charge: shapes (n_rollouts,)."""
        n, n_steps, _ = r.X.shape
        if self.step is None:
            d, idx = closest_approach(r.X, self.point, window=2)
            if self.charge == "end":
                idx = np.full(n, n_steps - 1)
        else:
            if not 0 <= self.step < n_steps:
                raise ValueError(f"ViaPoint.step={self.step} is outside 0..{n_steps - 1}")
            idx = np.full(n, self.step)
            d = norm(np.subtract(r.X[:, self.step], self.point, order=_POINTS))
        return idx, self.weight * d

    def __call__(self, r: Rollout) -> np.ndarray:
        out = np.zeros(r.X.shape[:2])
        idx, charge = self._charged(r)
        out[np.arange(len(idx)), idx] = charge
        return out

    def add_to(self, r: Rollout, total: np.ndarray) -> None:
        idx, charge = self._charged(r)
        total[np.arange(len(idx)), idx] += charge


@dataclass(frozen=True)
class PointDistance(_Term):
    """``eta_3 ||X_t - P||`` at every step: the literal reading of the new-RCM term."""

    point: np.ndarray = field(default=None)

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "point", _point(self.point, "PointDistance.point"))

    def __call__(self, r: Rollout) -> np.ndarray:
        return self.weight * norm(r.X - self.point)


@dataclass(frozen=True)
class TerminalGoal(_Term):
    """Terminal cost ``phi_{t_N} = w ||X_N - g||`` of eq. (11), at the last step."""

    goal: np.ndarray = field(default=None)

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "goal", _point(self.goal, "TerminalGoal.goal"))

    def _charge(self, r: Rollout) -> np.ndarray:
        """``w ||X_N - g||`` per rollout, shape (n_rollouts,)."""
        return self.weight * norm(np.subtract(r.X[:, -1], self.goal, order=_POINTS))

    def __call__(self, r: Rollout) -> np.ndarray:
        out = np.zeros(r.X.shape[:2])
        out[:, -1] = self._charge(r)
        return out

    def add_to(self, r: Rollout, total: np.ndarray) -> None:
        total[:, -1] += self._charge(r)


@dataclass(frozen=True)
class Cost:
    """A sum of terms: ``r_t`` plus the terminal cost, per rollout and step.

    Parameters
    ----------
    terms : tuple
        Cost terms, each a callable ``Rollout -> ndarray (n_rollouts, n_steps)``.
    """

    terms: tuple

    def __call__(self, r: Rollout) -> np.ndarray:
        """Cost per rollout and step, shape (n_rollouts, n_steps)."""
        if not self.terms:
            return np.zeros(r.X.shape[:2])
        total = self.terms[0](r)
        for term in self.terms[1:]:  # a handful of terms, each vectorised over rollouts
            if isinstance(term, _Term):
                term.add_to(r, total)
            else:
                total += term(r)
        return total

    def breakdown(self, r: Rollout) -> dict[str, np.ndarray]:
        """Each term's total per rollout, shape (n_rollouts,), keyed by class name."""
        out: dict[str, np.ndarray] = {}
        for term in self.terms:
            key = type(term).__name__
            out[key] = out.get(key, 0.0) + term(r).sum(axis=1)
        return out
