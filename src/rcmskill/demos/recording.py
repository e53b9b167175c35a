"""One recorded demonstration: its validation, and the normalisation to a common length."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["MAX_DISTANCE", "check_recording", "normalise"]

#: Positions farther than this from the robot base (metres) are refused as implausible.
MAX_DISTANCE = 3.0
COLUMNS = ("t", "x", "y", "z")


def normalise(recordings: list[tuple[Any, ...]], n_samples: int) -> np.ndarray:
    """Resample recordings linearly to ``n_samples`` equally spaced samples from t_0 to t_N.

    Parameters
    ----------
    recordings : list of (t, X) or (t, X, source)
        ``t`` : array_like, shape (n_i,), strictly increasing; ``X`` : array_like, shape (n_i, 3).
    n_samples : int
        Number of samples of each normalised demonstration, at least 2.

    Returns
    -------
    demos : ndarray, shape (n_demos, n_samples, 3)
    """
    if n_samples < 2:
        raise ValueError(f"n_samples must be at least 2, got {n_samples}")
    demos = np.empty((len(recordings), n_samples, 3))
    for i, (t, X, *_) in enumerate(recordings):
        t, X = check_recording(t, X, f"recording {i}")
        tn = np.linspace(t[0], t[-1], n_samples)
        demos[i] = np.column_stack([np.interp(tn, t, X[:, j]) for j in range(3)])
    return demos


def check_recording(
    t: ArrayLike,
    X: ArrayLike,
    source: str,
    lines: ArrayLike | None = None,
    max_distance: float | None = MAX_DISTANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """Validate one recording; raise ``ValueError`` naming ``source`` and where it failed.

    Checks shapes, at least 2 samples, finite values, strictly increasing time and positions
    within :data:`MAX_DISTANCE` of the robot base.

    Parameters
    ----------
    t : array_like, shape (n,)
        Time stamps, seconds.
    X : array_like, shape (n, 3)
        Tool-tip positions, metres.
    source : str
        Where the recording comes from (file name, array and index), starts every message.
    lines : array_like of int, shape (n,), optional
        File line of each sample (CSV); problems are reported as ``line i``, else ``sample i``.

    Returns
    -------
    t : ndarray, shape (n,)
    X : ndarray, shape (n, 3)
    """
    try:
        t, X = np.asarray(t, dtype=float), np.asarray(X, dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{source}: expected arrays of real numbers: {err}") from None
    if t.ndim != 1 or X.shape != (len(t), 3):
        raise ValueError(
            f"{source}: expected t of shape (n,) and X of shape (n, 3), got {t.shape} and {X.shape}"
        )
    if len(t) < 2:
        raise ValueError(f"{source}: {len(t)} sample(s), expected at least 2")

    def where(i: int) -> str:
        return f"{source}: line {int(lines[i])}" if lines is not None else f"{source}: sample {i}"

    tX = np.column_stack([t, X])
    bad = np.argwhere(~np.isfinite(tX))
    if len(bad):
        i, j = bad[0]
        raise ValueError(f"{where(i)}: {COLUMNS[j]}={tX[i, j]}, expected a finite number")
    step = np.flatnonzero(np.diff(t) <= 0)
    if len(step):
        i = step[0] + 1
        raise ValueError(
            f"{where(i)}: t={float(t[i])} is not greater than the previous t={float(t[i - 1])}"
        )
    if max_distance is None:
        return t, X
    far = np.flatnonzero(np.linalg.norm(X, axis=1) > max_distance)
    if len(far):
        i = far[0]
        raise ValueError(
            f"{where(i)}: position {X[i].tolist()} is {np.linalg.norm(X[i]):.3f} m "
            f"from the robot base, expected within {max_distance} m (in metres in the base "
            "frame: are demos.units and demos.transform right?)"
        )
    return t, X
