"""Distances between paths, points and lines, vectorised over leading axes."""

from __future__ import annotations

import numpy as np

__all__ = ["closest_approach", "distance_to_segment", "norm"]


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", u, v)


def norm(v: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis: shape (...) for ``v`` of shape (..., dim).

    The same as ``np.linalg.norm(v, axis=-1)``, several times faster for dim = 3.
    """
    return np.sqrt(_dot(v, v))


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
    along = (ax @ ab) / length2
    u = np.clip(along, 0.0, 1.0)
    # |ax - u ab|^2 = |ax|^2 - 2 u (ax . ab) + u^2 |ab|^2, without forming ax - u ab
    d2 = _dot(ax, ax) + length2 * u * (u - 2.0 * along)
    return np.sqrt(np.maximum(d2, 0.0))


def _segment_distance(P: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = P[..., :-1, :]
    ab = P[..., 1:, :] - a
    ac = c - a
    u = np.clip(_dot(ac, ab) / np.maximum(_dot(ab, ab), 1e-300), 0.0, 1.0)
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
    n_steps = P.shape[-2]
    offset = 0
    if window is not None:
        lead = P.shape[:-2]
        Q = P.reshape(-1, n_steps, P.shape[-1])
        diff = Q - c
        nearest = np.argmin(_dot(diff, diff), axis=-1)
        width = min(2 * window + 1, n_steps)
        lo = np.clip(nearest - window, 0, n_steps - width)
        rows = np.arange(len(Q))[:, None]
        P = Q[rows, lo[:, None] + np.arange(width)].reshape(*lead, width, P.shape[-1])
        offset = lo.reshape(lead)
    d, u = _segment_distance(P, c)
    seg = np.argmin(d, axis=-1)
    distance = np.take_along_axis(d, seg[..., None], axis=-1)[..., 0]
    u_best = np.take_along_axis(u, seg[..., None], axis=-1)[..., 0]
    return distance, offset + seg + (u_best >= 1.0)
