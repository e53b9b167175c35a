"""The synthetic hands-on demonstrator: a stand-in for the surgeon's seven demonstrations.

The paper's demonstrations are not published. :func:`record` stands in for the surgeon
(docs/method.md, "Demonstrations"): each demonstration starts at rest from its own point above the
phantom, reaches the incision P_RCM along a minimum-jerk (quintic) path, passes it exactly at its
own time with the insertion speed, and is inserted along the straight line to the goal, where it
ends at rest. Physiological tremor (8-12 Hz, tenths of a millimetre) and white sensor noise are
added, sampled at 1 kHz. :func:`~rcmskill.demos.recording.normalise` resamples recordings to a
common number of samples (time is then counted in samples); :func:`synthesize` does both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..core._settings import Rule, between, integer, nonnegative, point, setting
from ..core.paper import GOAL, N_STEPS, P_RCM
from .recording import normalise

__all__ = ["SyntheticDemos", "record", "synthesize"]


def _interval(lo: float, hi: float | None = None) -> Rule:
    top = "" if hi is None else f" < {hi}"
    return Rule(
        lambda v: len(v) == 2 and lo < v[0] <= v[1] and (hi is None or v[1] < hi),
        f"[low, high] with {lo} < low <= high{top}",
    )


@dataclass
class SyntheticDemos:
    """The synthetic demonstrator's settings (:func:`record`), the ``demos`` section's defaults.

    Attributes
    ----------
    n_demos : int
        Demonstrations (the paper's seven).
    n_samples : int
        Samples of each demonstration after normalisation.
    start_above_rcm : list of 3 float
        Centre of the starts relative to the incision, m.
    start_radius : float
        Radius of the ball the starts are drawn in, m (at most 0.1: a hand's reach above the
        incision).
    duration_range : [float, float]
        Each movement's duration is uniform in this interval, s.
    passage_range : [float, float]
        The incision's passage as a fraction of the movement, uniform in this interval.
    tremor_amplitude : float
        Peak tremor per axis, m (three sinusoids per axis in ``tremor_band``; at most 0.01).
    tremor_band : [float, float]
        Frequencies of the tremor, Hz.
    noise_std : float
        White sensor noise, m (at most 0.01).
    hold : [float, float]
        Seconds the tool is held still before and after the movement.
    balanced : bool
        Centre the starts on their ball's centre.
    rate : float
        Recording rate, Hz (1 to 10,000: the raw recordings hold ``rate`` times their
        duration samples each).
    """

    n_demos: int = setting(7, rule=integer(1, 1000))
    n_samples: int = setting(N_STEPS, rule=integer(3, 1_000_000))
    start_above_rcm: list[float] = setting(factory=lambda: [0.0, 0.0, 0.15], rule=point())
    start_radius: float = setting(0.05, rule=between(0.0, 0.1))
    duration_range: list[float] = setting(factory=lambda: [0.9, 1.3], rule=_interval(0.0, 60.0))
    passage_range: list[float] = setting(factory=lambda: [0.5, 0.65], rule=_interval(0.0, 1.0))
    tremor_amplitude: float = setting(1.5e-4, rule=between(0.0, 0.01))
    tremor_band: list[float] = setting(factory=lambda: [8.0, 12.0], rule=_interval(0.0))
    noise_std: float = setting(3e-5, rule=between(0.0, 0.01))
    hold: list[float] = setting(
        factory=lambda: [0.2, 0.3],
        rule=Rule(
            lambda v: len(v) == 2 and all(nonnegative.holds(x) for x in v), "two seconds >= 0"
        ),
    )
    balanced: bool = True
    rate: float = setting(1000.0, rule=between(1.0, 10_000.0))


def _check_interval(name: str, r: tuple[float, float], lo: float, hi: float) -> None:
    if not lo < r[0] <= r[1] < hi:
        raise ValueError(f"{name} must satisfy {lo} < low <= high < {hi}, got {r}")


def _tremor(
    rng: np.random.Generator,
    t: np.ndarray,
    amplitude: float,
    band: tuple[float, float],
    n_sines: int = 3,
) -> np.ndarray:
    """Sum of ``n_sines`` sinusoids per axis, peak at most ``amplitude``, tapered at both ends."""
    freq = rng.uniform(band[0], band[1], size=(n_sines, 3))
    phase = rng.uniform(0.0, 2.0 * np.pi, size=(n_sines, 3))
    weight = rng.uniform(0.5, 1.0, size=(n_sines, 3))
    weight *= amplitude / weight.sum(axis=0)
    y = np.sum(weight * np.sin(2.0 * np.pi * freq * t[:, None, None] + phase), axis=1)
    edge = 0.05 * t[-1]
    ramp = np.clip(np.minimum(t, t[-1] - t) / edge, 0.0, 1.0)
    return y * (0.5 - 0.5 * np.cos(np.pi * ramp))[:, None]


def _clean_path(
    start: np.ndarray, rcm: np.ndarray, goal: np.ndarray, t: np.ndarray, k: int
) -> np.ndarray:
    """Quintic to the RCM (reached at sample ``k`` with speed v*), quintic along the insertion."""
    axis = goal - rcm
    length = np.linalg.norm(axis)
    axis = axis / length
    t_a, t_b = t[k], t[-1] - t[k]
    v_star = length / t_b
    sa = t[: k + 1, None] / t_a
    h5 = 10 * sa**3 - 15 * sa**4 + 6 * sa**5  # position blend, zero end slopes
    h4 = -4 * sa**3 + 7 * sa**4 - 3 * sa**5  # end velocity, zero end position and acceleration
    phase_a = start + (rcm - start) * h5 + (v_star * t_a) * axis * h4
    sb = (t[k + 1 :, None] - t_a) / t_b
    phase_b = rcm + length * (sb + 4 * sb**3 - 7 * sb**4 + 3 * sb**5) * axis
    return np.concatenate([phase_a, phase_b])


def record(
    settings: SyntheticDemos | None = None,
    *,
    rcm: ArrayLike = P_RCM,
    goal: ArrayLike = GOAL,
    seed: int | np.random.Generator = 0,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Record synthetic hands-on demonstrations of the puncture at ``settings.rate`` Hz.

    Phase A is a quintic from the start, at rest, to ``rcm``, arriving with velocity
    v* = L_B / T_B along the insertion axis (unit vector from ``rcm`` to ``goal``) and zero
    acceleration; phase B is a quintic along the insertion line from v* to rest at ``goal``.
    Position, velocity and acceleration are continuous at the passage, which falls on a sample,
    so the clean path contains ``rcm`` exactly. Tremor and noise are added on top.

    Parameters
    ----------
    settings : SyntheticDemos, optional
        Default the project's. ``n_demos``; ``start_above_rcm``, the centre of the starts
        relative to ``rcm``, and ``start_radius``: starts are uniform in the ball of this radius
        (m) around it;
        ``duration_range``: each duration is uniform in this interval, seconds;
        ``passage_range``: time of the incision passage as a fraction of the duration;
        ``tremor_amplitude``: peak tremor per axis (m), three sinusoids per axis with
        frequencies uniform in ``tremor_band`` (Hz) and random phases, tapered to zero over the
        first and last 5%; ``noise_std``: standard deviation of the white sensor noise (m);
        ``hold``: seconds the tool is held still at the start before the movement and at the
        goal after it (no tremor while held; the sensor noise goes on; with them every
        normalised demonstration begins and ends at rest, which is what lets a K = 10 GMR,
        linear within each component, start on the start and end on the goal, docs/method.md);
        ``balanced``: shift the starts together so that their mean is the centre (then shrink
        them towards it if one left the ball), so the demonstrated skill starts there on
        average; ``rate``: sampling rate, Hz.
    rcm, goal : array_like, shape (3,)
        Incision and target, metres; default the paper's P_RCM and goal.
    seed : int or Generator
        Seeds the one generator ``np.random.default_rng(seed)`` that makes every draw. The draws
        do not depend on the amplitudes, so zero tremor and noise with the same seed give the
        clean paths of the same demonstrations.

    Returns
    -------
    recordings : list of (t, X)
        ``t`` : ndarray, shape (n_i,), seconds from 0; ``X`` : ndarray, shape (n_i, 3), metres.
    """
    settings = SyntheticDemos() if settings is None else settings
    rcm, goal = np.asarray(rcm, dtype=float), np.asarray(goal, dtype=float)
    center = rcm + np.asarray(settings.start_above_rcm, dtype=float)
    n_demos, rate, start_radius = int(settings.n_demos), float(settings.rate), settings.start_radius
    tremor_amplitude, noise_std = settings.tremor_amplitude, settings.noise_std
    hold, tremor_band = tuple(settings.hold), tuple(settings.tremor_band)
    duration_range, passage_range = tuple(settings.duration_range), tuple(settings.passage_range)
    if n_demos < 1 or rate <= 0 or min(start_radius, tremor_amplitude, noise_std, *hold) < 0:
        raise ValueError(
            "need n_demos >= 1, rate > 0 and non-negative start_radius, tremor_amplitude, "
            f"noise_std and hold; got {n_demos}, {rate}, {start_radius}, {tremor_amplitude}, "
            f"{noise_std}, {hold}"
        )
    n_lead, n_hold = (int(round(h * rate)) for h in hold)
    _check_interval("duration_range", duration_range, 2.0 / rate, np.inf)
    _check_interval("passage_range", passage_range, 0.0, 1.0)
    _check_interval("tremor_band", tremor_band, 0.0, rate / 2.0)
    if np.linalg.norm(goal - rcm) == 0.0:
        raise ValueError("goal must differ from rcm: the insertion axis is undefined")
    rngs = np.random.default_rng(seed).spawn(n_demos)
    # one child generator per demonstration: its draws do not shift when another
    # demonstration is longer (a longer hold) or the amplitudes change
    offsets = np.empty((n_demos, 3))
    for i, rng in enumerate(rngs):
        direction = rng.standard_normal(3)
        direction /= np.linalg.norm(direction)
        offsets[i] = start_radius * rng.uniform() ** (1.0 / 3.0) * direction
    if settings.balanced and n_demos > 1:
        offsets -= offsets.mean(axis=0)
        longest = np.linalg.norm(offsets, axis=1).max()
        if longest > start_radius:
            offsets *= start_radius / longest
    recordings = []
    for rng, offset in zip(rngs, offsets, strict=True):
        n = int(round(rng.uniform(*duration_range) * rate)) + 1
        k = min(max(int(round(rng.uniform(*passage_range) * (n - 1))), 1), n - 2)
        t = np.arange(n_lead + n + n_hold) / rate
        path = _clean_path(center + offset, rcm, goal, t[:n], k)
        X = np.concatenate([np.tile(path[0], (n_lead, 1)), path, np.tile(goal, (n_hold, 1))])
        X[n_lead : n_lead + n] += _tremor(rng, t[:n], tremor_amplitude, tremor_band)
        X = X + noise_std * rng.standard_normal((len(t), 3))
        recordings.append((t, X))
    return recordings


def synthesize(
    settings: SyntheticDemos | None = None,
    *,
    rcm: ArrayLike = P_RCM,
    goal: ArrayLike = GOAL,
    seed: int | np.random.Generator = 0,
) -> np.ndarray:
    """Synthetic demonstrations, normalised: ``normalise(record(...), settings.n_samples)``.

    Arguments are those of :func:`record`. Returns ndarray, shape (n_demos, n_samples, 3).

    Examples
    --------
    >>> X = synthesize(seed=0)       # the paper's seven, (7, 1000, 3), m
    """
    settings = SyntheticDemos() if settings is None else settings
    return normalise(record(settings, rcm=rcm, goal=goal, seed=seed), int(settings.n_samples))
