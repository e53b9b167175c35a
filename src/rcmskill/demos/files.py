"""Real demonstrations from files: CSV or NPZ, converted to metres in the robot base frame.

:func:`load_recordings` reads a file, a directory or a glob pattern: CSV files with the header
``t,x,y,z`` (one demonstration each) or NPZ files (key ``X`` or ``demos``, optional ``t``); every
file is validated (:func:`~rcmskill.demos.recording.check_recording`) before anything is
returned, and an error names the file, the line and what was expected.
"""

from __future__ import annotations

import csv
import enum
import glob
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core._settings import integer, positive, setting
from ..core.paper import N_STEPS
from .recording import COLUMNS, check_recording, normalise

__all__ = ["FileDemos", "Units", "load", "load_recordings", "save_csv", "sensor_to_base"]

_SUFFIXES = (".csv", ".npz")


class Units(enum.StrEnum):
    """The unit of recorded positions."""

    m = "m"
    mm = "mm"


#: Metres per unit of the recorded positions.
SCALE = {Units.m: 1.0, Units.mm: 1e-3}


@dataclass
class FileDemos:
    """Demonstrations from files (:func:`load`): a file, a directory or a glob.

    Attributes
    ----------
    path : str
        The file, directory or glob pattern.
    n_samples : int
        Samples of each demonstration after normalisation.
    rate : float
        Sampling rate of NPZ recordings that hold no ``t``, Hz.
    units : Units
        Unit of the recorded positions.
    transform : None, 4x4 nested list or [x, y, z, qx, qy, qz, qw]
        Pose of the sensor frame in the robot base frame (position in ``units``, unit
        quaternion); None for none.
    rcm_tolerance : float
        How close every demonstration must pass the incision, m.
    """

    path: str = "???"
    n_samples: int = setting(N_STEPS, rule=integer(3, 1_000_000))
    rate: float = setting(1000.0, rule=positive)
    units: Units = Units.m
    transform: Any = None
    rcm_tolerance: float = setting(0.002, rule=positive)


def sensor_to_base(units: Units | str = Units.m, transform=None) -> tuple[np.ndarray, np.ndarray]:
    """The map from recorded positions to metres in the robot base frame: ``X -> X @ A.T + b``.

    Parameters
    ----------
    units : {"m", "mm"}
        Unit of the recorded positions (``demos.units``).
    transform : None, 4x4 nested list or [x, y, z, qx, qy, qz, qw]
        Pose of the sensor frame in the base frame (``demos.transform``): a homogeneous matrix
        (its translation in ``units``) or a position (in ``units``) and a unit quaternion
        (x, y, z, w); None for the identity.

    Returns
    -------
    A : ndarray, shape (3, 3)
        Rotation times the unit's scale.
    b : ndarray, shape (3,)
        Translation, m.
    """
    if units not in tuple(Units):
        raise ValueError(f"demos.units must be one of {[u.value for u in Units]}, got {units!r}")
    scale = SCALE[Units(units)]
    if transform is None:
        return scale * np.eye(3), np.zeros(3)
    try:
        T = np.asarray(transform, dtype=float)
    except (TypeError, ValueError):
        T = np.zeros(0)
    if T.shape == (4, 4):
        if not np.all(np.isfinite(T)) or not np.allclose(T[3], [0, 0, 0, 1]):
            raise ValueError(
                "demos.transform: the last row of a 4x4 pose must be [0, 0, 0, 1], "
                f"got {T[3].tolist()}"
            )
        R, p = T[:3, :3], T[:3, 3]
        err = float(np.abs(R.T @ R - np.eye(3)).max())
        if err > 1e-6 or np.linalg.det(R) < 0:
            raise ValueError(
                f"demos.transform: the 3x3 rotation block is not a rotation (|R^T R - I| = "
                f"{err:.1e}, det = {np.linalg.det(R):.3f})"
            )
    elif T.shape == (7,) and np.all(np.isfinite(T)):
        p, q = T[:3], T[3:]
        if abs(np.linalg.norm(q) - 1.0) > 1e-6:
            raise ValueError(
                f"demos.transform: the quaternion [qx, qy, qz, qw] = {q.tolist()} must have unit "
                f"norm, got {np.linalg.norm(q):.6f}"
            )
        R = Rotation.from_quat(q).as_matrix()
    else:
        raise ValueError(
            "demos.transform must be a 4x4 homogeneous matrix or [x, y, z, qx, qy, qz, qw], "
            f"got {transform!r}"
        )
    return scale * R, scale * p


def _read_csv(path: Path, to_base) -> list[tuple[np.ndarray, np.ndarray, str]]:
    src = str(path)
    try:
        return _parse_csv(path, src, to_base)
    except UnicodeDecodeError as e:
        line = path.read_bytes()[: e.start].count(b"\n") + 1
        raise ValueError(
            f"{src}: line {line}: not UTF-8 text (byte {e.object[e.start]:#04x}): expected a CSV "
            "of numbers with the header 't,x,y,z'"
        ) from None


def _parse_csv(path: Path, src: str, to_base) -> list[tuple[np.ndarray, np.ndarray, str]]:
    with open(path, newline="", encoding="utf-8-sig") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            raise ValueError(f"{src}: empty file, expected the header line 't,x,y,z'")
        if tuple(c.strip() for c in header) != COLUMNS:
            got = ",".join(header)
            raise ValueError(f"{src}: line 1: expected the header 't,x,y,z', got {got!r}")
        rows, lines = [], []
        for row in reader:
            if not row:
                continue
            if len(row) != 4:
                raise ValueError(
                    f"{src}: line {reader.line_num}: expected 4 cells (t,x,y,z), got {len(row)}"
                )
            values = []
            for name, cell in zip(COLUMNS, row, strict=True):
                try:
                    values.append(float(cell))
                except ValueError:
                    raise ValueError(
                        f"{src}: line {reader.line_num}: {name}={cell!r} is not a number"
                    ) from None
            rows.append(values)
            lines.append(reader.line_num)
    if not rows:
        raise ValueError(f"{src}: no data after the header, expected at least 2 samples")
    data = np.array(rows)
    # the raw cells first (a NaN is named in its own column), then the positions in the base frame
    check_recording(data[:, 0], data[:, 1:], src, lines, max_distance=None)
    t, X = check_recording(data[:, 0], to_base(data[:, 1:]), src, lines)
    return [(t, X, src)]


def _read_npz(path: Path, to_base, rate: float) -> list[tuple[np.ndarray, np.ndarray, str]]:
    src = str(path)
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in ("X", "demos", "t") if k in npz.files}
    except (OSError, EOFError, TypeError, ValueError, zipfile.BadZipFile) as err:
        with open(path, "rb") as f:
            zipped = f.read(4) == b"PK\x03\x04"
        why = err if zipped else "it is not a zip archive (an .npz file is one, from numpy.savez)"
        msg = f"{src}: cannot read as an NPZ archive (allow_pickle=False): {why}"
        raise ValueError(msg) from None
    key = next((k for k in ("X", "demos") if k in arrays), None)
    if key is None:
        raise ValueError(f"{src}: no array 'X' or 'demos' (positions) in the file")
    arrays.pop("demos" if key == "X" else "X", None)
    for k, a in arrays.items():
        if a.dtype.kind not in "iuf":
            raise ValueError(f"{src}: array {k!r} has dtype {a.dtype}, expected real numbers")
    X = arrays[key]
    if X.ndim not in (2, 3) or X.shape[-1] != 3:
        raise ValueError(
            f"{src}: array {key!r} has shape {X.shape}, expected (n, 3) or (n_demos, n, 3)"
        )
    stacked = X.ndim == 3
    Xs = X if stacked else X[None]
    t = arrays.get("t", np.arange(Xs.shape[1]) / rate)
    if t.shape not in ((Xs.shape[1],), Xs.shape[:2]):
        raise ValueError(
            f"{src}: array 't' has shape {t.shape}, expected ({Xs.shape[1]},)"
            + (f" or {Xs.shape[:2]}" if stacked else "")
        )
    ts = np.broadcast_to(t, Xs.shape[:2])
    out = []
    for i in range(len(Xs)):
        name = f"{src}: {key}[{i}]" if stacked else f"{src}: {key}"
        check_recording(ts[i], Xs[i], name, max_distance=None)
        out.append((*check_recording(ts[i], to_base(Xs[i]), name), name))
    return out


def _resolve(path: str | os.PathLike[str]) -> list[Path]:
    s = os.fspath(path)
    if any(c in s for c in "*?["):
        files = [Path(p) for p in sorted(glob.glob(s)) if Path(p).is_file()]
        files = [p for p in files if p.suffix.lower() in _SUFFIXES]
    elif Path(s).is_dir():
        files = sorted(
            (p for p in Path(s).iterdir() if p.is_file() and p.suffix.lower() in _SUFFIXES),
            key=lambda p: p.name,
        )
    elif Path(s).is_file():
        if Path(s).suffix.lower() not in _SUFFIXES:
            raise ValueError(f"{s}: unsupported file type, expected .csv or .npz")
        files = [Path(s)]
    else:
        files = []
    if not files:
        raise ValueError(f"{s}: no .csv or .npz demonstration files found")
    return files


def load_recordings(
    path: str | os.PathLike[str],
    *,
    rate: float = FileDemos.rate,
    units: Units | str = FileDemos.units,
    transform=FileDemos.transform,
) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """Read and validate demonstrations from a file, a directory or a glob pattern.

    A directory contributes all its ``*.csv`` and ``*.npz`` files, sorted by name. CSV: header
    ``t,x,y,z``, t in seconds, one demonstration per file, blank lines skipped. NPZ (read with
    ``allow_pickle=False``): positions under ``X`` or ``demos``, shape (n, 3) or
    (n_demos, n, 3); optional ``t``, shape (n,) or (n_demos, n), else sampled at ``rate``;
    other keys ignored. Positions are converted to metres in the robot base frame
    (:func:`sensor_to_base`) and every file is validated there (:func:`check_recording`) before
    anything is returned.

    Parameters
    ----------
    path : str or PathLike
    rate : float
        Sampling rate of NPZ recordings without ``t``, Hz.
    units, transform
        See :func:`sensor_to_base`.

    Returns
    -------
    recordings : list of (t, X, source)
        ``t`` : ndarray, shape (n_i,); ``X`` : ndarray, shape (n_i, 3), m, base frame;
        ``source`` : str.
    """
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"demos.rate must be positive, got {rate}")
    A, b = sensor_to_base(units, transform)

    def to_base(X: np.ndarray) -> np.ndarray:
        return X @ A.T + b

    out = []
    for p in _resolve(path):
        out += _read_csv(p, to_base) if p.suffix.lower() == ".csv" else _read_npz(p, to_base, rate)
    return out


def load(
    path: str | os.PathLike[str],
    n_samples: int = FileDemos.n_samples,
    *,
    rate: float = FileDemos.rate,
    units: Units | str = FileDemos.units,
    transform=FileDemos.transform,
) -> np.ndarray:
    """Read, validate and normalise demonstrations (see :func:`load_recordings`).

    Returns ndarray, shape (n_demos, n_samples, 3), m, base frame.
    """
    return normalise(load_recordings(path, rate=rate, units=units, transform=transform), n_samples)


def save_csv(path: str | os.PathLike[str], t: ArrayLike, X: ArrayLike) -> None:
    """Write one demonstration as CSV with the header ``t,x,y,z`` (full float precision).

    Parameters
    ----------
    path : str or PathLike
    t : array_like, shape (n,), seconds
    X : array_like, shape (n, 3), metres
    """
    t, X = check_recording(t, X, os.fspath(path))
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        writer.writerows(np.column_stack([t, X]).tolist())
