"""Where demonstrations pass the incision, when it is not given."""

from __future__ import annotations

import numpy as np

from ..core.geometry import closest_approach

__all__ = ["estimate_rcm"]


def estimate_rcm(
    demos: np.ndarray, keep: tuple[float, float] = (0.1, 0.9)
) -> tuple[np.ndarray, np.ndarray]:
    """The incision estimated from demonstrations: where their paths come together.

    Every demonstration passes the incision and is then inserted along the same line to the
    goal, so every point of that line is passed by all of them; the incision is its upstream
    end. Along the first demonstration (between the fractions ``keep`` of its arc length, away
    from the rests at the start and the goal), ``m(q)`` is the largest closest approach of any
    demonstration to the sample ``q``; the estimate is the first sample with
    ``m(q) <= 2 min m + 0.1 mm`` (the demonstrations' own scatter, tremor and noise, sets the
    band).

    Parameters
    ----------
    demos : ndarray, shape (n_demos, n_samples, 3)
    keep : (float, float)
        The fractions of the first demonstration's arc length searched, ``0 <= lo < hi <= 1``.

    Returns
    -------
    point : ndarray, shape (3,)
    distances : ndarray, shape (n_demos,)
        Each demonstration's closest approach to it, m.
    """
    X = np.asarray(demos, dtype=float)
    if X.ndim != 3 or X.shape[2] != 3 or X.shape[1] < 2:
        raise ValueError(f"demos must have shape (n_demos, n_samples >= 2, 3), got {X.shape}")
    if not 0.0 <= keep[0] < keep[1] <= 1.0:
        raise ValueError(f"keep must satisfy 0 <= lo < hi <= 1, got {keep}")
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(X[0], axis=0), axis=1))]
    frac = s / max(s[-1], 1e-300)
    candidates = X[0][(frac >= keep[0]) & (frac <= keep[1])]
    if len(candidates) == 0:
        candidates = X[0]
    # closest approach of every demonstration to every candidate: (n_demos, n_candidates)
    d = np.stack([_approach(x, candidates) for x in X])
    m = d.max(axis=0)
    first = int(np.flatnonzero(m <= 2.0 * m.min() + 1e-4)[0])
    point = candidates[first]
    return point, closest_approach(X, point)[0]


def _approach(path: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Closest approach of a polyline (n, 3) to each of ``points`` (m, 3), shape (m,)."""
    a, ab = path[:-1], np.diff(path, axis=0)
    out = np.empty(len(points))
    for i in range(0, len(points), 256):  # chunks of (256, n) segments
        q = points[i : i + 256, None, :]
        u = np.clip(np.einsum("mni,ni->mn", q - a, ab) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
        out[i : i + 256] = np.linalg.norm(q - a - u[..., None] * ab, axis=2).min(axis=1)
    return out
