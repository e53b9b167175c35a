"""Distances between paths, points and lines, vectorised over leading axes."""

from __future__ import annotations

import numpy as np

__all__ = ["closest_approach", "distance_to_segment", "norm", "polyline_distance"]


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", u, v)


def _sqrt(d2: np.ndarray) -> np.ndarray:
    """``sqrt(d2)``, in place where ``d2`` is an array (a 0-d input gives a scalar)."""
    return np.sqrt(d2, out=d2) if np.ndim(d2) else np.sqrt(d2)


def norm(v: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis: shape (...) for ``v`` of shape (..., dim).

    The same as ``np.linalg.norm(v, axis=-1)``, several times faster for dim = 3.
    """
    return _sqrt(_dot(v, v))


def distance_to_segment(X: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points to the segment from ``a`` to ``b``.

    Parameters
    ----------
    X : ndarray, shape (..., dim)
        Points.
    a, b : ndarray, shape (dim,)
        End points of the segment (for eta_1's d_X: start and goal).

    Returns
    -------
    d : ndarray, shape (...)
        Euclidean distance of each point to the closest point of the segment.
    """
    a = np.asarray(a, dtype=float)
    ab = np.asarray(b, dtype=float) - a
    length2 = max(float(ab @ ab), 1e-300)
    ax = np.asarray(X, dtype=float) - a
    along = np.asarray(ax @ ab)
    along /= length2
    u = np.clip(along, 0.0, 1.0)
    # |ax - u ab|^2 = |ax|^2 + |ab|^2 u (u - 2 along), without forming ax - u ab; every
    # step in place, on arrays of shape (...)
    d2 = np.asarray(_dot(ax, ax))
    along *= 2.0
    np.subtract(u, along, out=along)  # u - 2 along
    u *= length2
    u *= along
    d2 += u
    np.maximum(d2, 0.0, out=d2)
    return _sqrt(d2 if d2.ndim else d2[()])


def _segment_distance(P: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = P[..., :-1, :]
    ab = P[..., 1:, :] - a
    ac = c - a
    u = _dot(ac, ab) / np.maximum(_dot(ab, ab), 1e-300)
    np.minimum(np.maximum(u, 0.0, out=u), 1.0, out=u)  # clipped to the segment
    return norm(ac - u[..., None] * ab), u


def closest_approach(
    paths: np.ndarray, point: np.ndarray, window: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """How close a sampled path comes to a point, between samples included.

    The path is read as the polyline through its samples, so a path that passes
    a point between two samples is not charged the sampling gap.

    Parameters
    ----------
    paths : ndarray, shape (..., n_steps, dim)
        Sampled paths, ``n_steps >= 2``.
    point : ndarray, shape (dim,)
        The point (an RCM, a via point).
    window : int, optional
        Look only at the segments within ``window`` samples of the nearest
        sample (fast; exact unless a far segment passes closer than the
        segments next to the nearest sample). ``None``: every segment.

    Returns
    -------
    distance : ndarray, shape (...)
        Smallest distance of the polyline to the point.
    index : ndarray of int, shape (...)
        Sample index at the start of the closest segment, or of the closest
        sample where that is the end point (a time step ``0 <= i < n_steps``).
    """
    P = np.asarray(paths, dtype=float)
    if P.ndim < 2 or P.shape[-2] < 2:
        raise ValueError(f"paths must have shape (..., n_steps >= 2, dim), got {P.shape}")
    c = np.asarray(point, dtype=float)
    lead, n_steps = P.shape[:-2], P.shape[-2]
    offset = 0
    if window is not None:
        Q = P.reshape(-1, n_steps, P.shape[-1])
        diff = Q - c
        nearest = np.argmin(_dot(diff, diff), axis=-1)
        width = min(2 * window + 1, n_steps)
        offset = np.minimum(np.maximum(nearest - window, 0), n_steps - width)  # first sample
        P = Q[np.arange(len(Q))[:, None], offset[:, None] + np.arange(width)]
    d, u = _segment_distance(P, c)  # (..., n_segments), flattened to (paths, n_segments)
    d, u = d.reshape(-1, d.shape[-1]), u.reshape(-1, u.shape[-1])
    seg = np.argmin(d, axis=-1)
    rows = np.arange(len(d))
    index = offset + seg + (u[rows, seg] >= 1.0)
    return d[rows, seg].reshape(lead), index.reshape(lead)[()]


def polyline_distance(points: np.ndarray, polyline: np.ndarray, chunk: int = 128) -> np.ndarray:
    """Distance of each point to a polyline: the nearest point of any of its segments.

    How far a path is from another *as a curve*, whatever the timing along it (Fig. 6 draws
    paths in space): a sample ``i`` of ``points`` is measured to the whole polyline, not to its
    sample ``i``.

    Parameters
    ----------
    points : ndarray, shape (..., n, dim)
    polyline : ndarray, shape (m, dim)
        ``m >= 2`` vertices.
    chunk : int
        Points measured at once (memory ``chunk * m * dim`` floats).

    Returns
    -------
    ndarray, shape (..., n)
    """
    P = np.asarray(points, dtype=float)
    L = np.asarray(polyline, dtype=float)
    if L.ndim != 2 or len(L) < 2 or P.shape[-1] != L.shape[1]:
        raise ValueError(
            f"polyline must have shape (m >= 2, {P.shape[-1]}) like the points, got {L.shape}"
        )
    lead = P.shape[:-1]
    flat = P.reshape(-1, P.shape[-1])
    a, ab = L[:-1], np.diff(L, axis=0)
    ab2 = np.maximum(_dot(ab, ab), 1e-300)
    out = np.empty(len(flat))
    for i in range(0, len(flat), chunk):
        ap = flat[i : i + chunk, None, :] - a  # (c, m - 1, dim)
        along = np.einsum("cmj,mj->cm", ap, ab)
        u = np.clip(along / ab2, 0.0, 1.0)
        d2 = _dot(ap, ap) - 2.0 * u * along + u * u * ab2  # |ap - u ab|^2
        out[i : i + chunk] = np.sqrt(np.maximum(d2.min(axis=1), 0.0))
    return out.reshape(lead)
