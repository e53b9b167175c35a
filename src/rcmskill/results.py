"""Writing results: one helper for the notebooks, and the staging the pipeline runs in.

Layout of a results folder::

    notebooks/NN_name.ipynb     executed copies
    figures/figNN_what.png|pdf  the paper's figures
    figures/figNN_what.gif      animations (the robot run)
    data/<name>.npz             the arrays behind each figure
    metrics.json                {notebook name: {metric: value}}
    config.yaml                 the composed config of the run

Every file is written to a temporary name and renamed, so a reader never sees
half a file; :func:`stage` and :func:`commit` let a whole run write into a copy
of the folder and swap it in at the end, so an earlier run's results are never
half-overwritten or lost.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = ["commit", "discard", "read_metrics", "save", "save_gif", "stage"]


_UMASK = os.umask(0o022)  # read once (umask can only be read by setting it) ...
os.umask(_UMASK)  # ... and put back


def _atomic_write(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_UMASK)  # as open() would make it, not mkstemp's 0600
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _check_frames(frames: Sequence[np.ndarray], fps: float) -> None:
    if len(frames) == 0:
        raise ValueError("frames is empty")
    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps}")
    shapes = {np.shape(f) for f in frames}
    if len(shapes) != 1 or len(next(iter(shapes))) != 3 or next(iter(shapes))[2] != 3:
        raise ValueError(f"frames must share one shape (height, width, 3), got {sorted(shapes)}")


def save_gif(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float = 20.0) -> Path:
    """Write frames as an animated GIF that loops.

    Parameters
    ----------
    frames : sequence of ndarray of uint8, shape (height, width, 3)
        The images, all of one size.
    path : str or Path
        Output file.
    fps : float
        Frames per second.

    Returns
    -------
    path : Path
    """
    from PIL import Image

    _check_frames(frames, fps)
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    path = Path(path)
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000.0 / fps),
        loop=0,
    )
    return path


def read_metrics(results_dir: str | os.PathLike) -> dict:
    """``metrics.json`` of a results folder, or ``{}``."""
    path = Path(results_dir) / "metrics.json"
    return json.loads(path.read_text()) if path.exists() else {}


def save(
    results_dir: str | os.PathLike,
    name: str,
    *,
    figures: Mapping | None = None,
    data: Mapping[str, np.ndarray] | None = None,
    metrics: Mapping | None = None,
    animations: Mapping[str, tuple[Sequence[np.ndarray], float]] | None = None,
) -> dict[str, list[str]]:
    """Save a notebook's figures, arrays and metrics.

    Parameters
    ----------
    results_dir : path
    name : str
        The notebook's name (``pi2_new_rcm``): keys ``data/<name>.npz`` and
        the entry of ``metrics.json``.
    figures : mapping of str to matplotlib Figure
        ``figNN_what`` -> figure; saved as ``figures/figNN_what.png`` and ``.pdf``.
    data : mapping of str to ndarray
        Saved together as ``data/<name>.npz``.
    metrics : mapping of str to number
        Merged into ``metrics.json`` under ``name`` (locked against a notebook
        running beside this one).
    animations : mapping of str to (frames, fps)
        ``figNN_what`` -> RGB frames (uint8, (height, width, 3)) and frames per
        second; saved as ``figures/figNN_what.gif`` (:func:`save_gif`).

    Returns
    -------
    dict
        The paths written, by kind.
    """
    root = Path(results_dir)
    for stem, (frames, fps) in (animations or {}).items():
        try:  # before anything is written, so that a bad animation leaves no half-saved set
            _check_frames(frames, fps)
        except ValueError as e:
            raise ValueError(f"animation {stem}: {e}") from None
    written: dict[str, list[str]] = {"figures": [], "data": [], "metrics": []}
    for stem, fig in (figures or {}).items():
        for ext in ("png", "pdf"):
            path = root / "figures" / f"{stem}.{ext}"
            _atomic_write(path, lambda tmp, fig=fig, ext=ext: fig.savefig(tmp, format=ext))
            written["figures"].append(str(path))
    for stem, (frames, fps) in (animations or {}).items():
        path = root / "figures" / f"{stem}.gif"
        _atomic_write(path, lambda tmp, fr=frames, fps=fps: save_gif(fr, tmp, fps))
        written["figures"].append(str(path))
    if data:
        arrays = {k: np.asarray(v) for k, v in data.items()}
        path = root / "data" / f"{name}.npz"

        def write_npz(tmp):
            with open(tmp, "wb") as f:
                np.savez(f, **arrays)

        _atomic_write(path, write_npz)
        written["data"].append(str(path))
    if metrics is not None:
        root.mkdir(parents=True, exist_ok=True)
        fd = os.open(root, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            merged = read_metrics(root)
            merged[name] = _plain(dict(metrics))
            text = json.dumps(merged, indent=2, sort_keys=True) + "\n"
            _atomic_write(root / "metrics.json", lambda tmp: Path(tmp).write_text(text))
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
        written["metrics"].append(str(root / "metrics.json"))
    return written


def stage(results_dir: str | os.PathLike) -> Path:
    """A working copy of ``results_dir`` beside it (empty if there is none yet)."""
    final = Path(results_dir).resolve()
    final.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{final.name}.staging-"))
    os.chmod(work, 0o777 & ~_UMASK)  # it becomes the results folder: as mkdir would make it
    if final.exists():
        shutil.copytree(final, work, dirs_exist_ok=True)
    return work


def commit(work: str | os.PathLike, results_dir: str | os.PathLike) -> Path:
    """Swap the working copy in for ``results_dir``: two renames, no copy."""
    work, final = Path(work), Path(results_dir).resolve()
    old = None
    if final.exists():
        old = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{final.name}.old-"))
        os.rmdir(old)
        os.rename(final, old)
    os.rename(work, final)
    if old is not None:
        shutil.rmtree(old)
    return final


def discard(work: str | os.PathLike, keep_as: str | os.PathLike | None = None) -> Path | None:
    """Drop a working copy, or keep it under ``keep_as`` (replacing what was there)."""
    work = Path(work)
    if keep_as is None:
        shutil.rmtree(work, ignore_errors=True)
        return None
    keep = Path(keep_as)
    if keep.exists():
        shutil.rmtree(keep)
    os.rename(work, keep)
    return keep
