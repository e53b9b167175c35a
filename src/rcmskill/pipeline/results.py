"""Writing results: one helper for the notebooks, and the staging the pipeline runs in.

Layout of a results folder::

    notebooks/NN_name.ipynb     executed copies (the app's runs)
    figures/figNN_what.png|pdf  the paper's figures, the code's version in their metadata
    figures/figNN_what.gif      animations (the robot run)
    data/<name>.npz             the arrays behind each figure
    metrics.json                {notebook: {metric: value, ..., "claims": {claim: verdict}}}
    timings.json                {notebook: {timing: seconds or ratio}} (differs run to run)
    config.yaml                 the config that made every file here
    provenance.json             code, machine, packages, command, times (the app's runs)

Every file is written to a temporary name and renamed, so a reader never sees
half a file; :func:`stage` and :func:`commit` let a whole run write into a copy
of the folder and swap it in at the end, so an earlier run's results are never
half-overwritten or lost. Everything but ``timings.json`` and ``provenance.json`` is
byte-identical when the same config runs again on the same machine: no dates in the PNG,
PDF or NPZ files, a deterministic GIF.
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
import shutil
import signal
import tempfile
import threading
import zipfile
from collections.abc import Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

__all__ = [
    "RUN_MARKER",
    "Busy",
    "Hold",
    "atomic_write",
    "commit",
    "discard",
    "read_metrics",
    "save",
    "save_gif",
    "save_npz",
    "stage",
]

#: A file the app puts into its working copy: notebooks that find it leave ``config.yaml`` to
#: the app (which writes the run's whole config) instead of writing their own.
RUN_MARKER = ".rcmskill-run"
#: The zip timestamp of every array in an NPZ file (the earliest a zip can hold).
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


def _fresh(parent: Path, prefix: str, suffix: str = "", *, folder: bool = False) -> Path:
    """A new file (or folder) of a random name in ``parent``, its mode as ``open()`` (``mkdir``)
    would make it under the process's umask (``tempfile``'s are 0600 and 0700)."""
    for _ in range(100):
        path = parent / f"{prefix}{secrets.token_hex(4)}{suffix}"
        try:
            if folder:
                os.mkdir(path, 0o777)
            else:
                os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return path
    raise FileExistsError(f"no free name {prefix}*{suffix} in {parent}")


def atomic_write(path: Path, write) -> None:
    """Write ``path`` through ``write(tmp)`` into a temporary file beside it, then rename it in:
    a reader never sees half a file, and an error leaves the old one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _fresh(path.parent, f".{path.name}.", path.suffix)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _plain(value):
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None  # JSON has no NaN: a metric that could not be measured is null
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


def save_gif(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float) -> Path:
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
    # one palette for every frame, from a sample of them, and no dithering: ten times faster
    # than PIL's per-frame quantisation, and the same palette frame to frame (no flicker)
    frames = [np.asarray(f, dtype=np.uint8) for f in frames]
    sample = np.concatenate(frames[:: max(1, len(frames) // 10)], axis=0)
    palette = Image.fromarray(sample).quantize(256, method=Image.Quantize.FASTOCTREE)
    images = [
        Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames
    ]
    path = Path(path)
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000.0 / fps),
        loop=0,
        optimize=False,
    )
    return path


def save_npz(path: str | os.PathLike, arrays: Mapping[str, np.ndarray]) -> None:
    """Write arrays as an uncompressed NPZ that :func:`numpy.load` reads, byte for byte the
    same for the same arrays (``numpy.savez`` stamps each member with the current time)."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_EPOCH)
            info.external_attr = 0o644 << 16
            with zf.open(info, "w", force_zip64=True) as fid:
                np.lib.format.write_array(fid, np.asanyarray(value), allow_pickle=False)


def read_metrics(results_dir: str | os.PathLike, name: str = "metrics.json") -> dict:
    """``metrics.json`` (or another JSON file) of a results folder, or ``{}``."""
    path = Path(results_dir) / name
    return json.loads(path.read_text()) if path.exists() else {}


def _merge_json(root: Path, file: str, name: str, entry: Mapping) -> None:
    """Set ``entry`` under ``name`` in ``root/file``, locked against a notebook beside this one."""
    root.mkdir(parents=True, exist_ok=True)
    fd = os.open(root, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        merged = read_metrics(root, file)
        merged[name] = _plain(dict(entry))
        text = json.dumps(merged, indent=2, sort_keys=True) + "\n"
        atomic_write(root / file, lambda tmp: Path(tmp).write_text(text))
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def save(results_dir: str | os.PathLike, outcome, *, config=None) -> dict[str, list[str]]:
    """Save a notebook's outcome: figures, arrays, metrics with its claims, and timings.

    Parameters
    ----------
    results_dir : path
    outcome : rcmskill.experiments.Outcome
        ``name`` keys ``data/<name>.npz`` and the entries of ``metrics.json`` and
        ``timings.json``; ``figures`` (``figNN_what`` -> Figure) are saved as PNG and PDF with
        the code's version in their metadata; ``animations`` (``figNN_what`` -> (frames, fps))
        as GIF.
    config : rcmskill.pipeline.config.Config, optional
        Written as ``config.yaml`` beside the results, unless the folder is an app run's
        working copy (the app writes the run's whole config there).

    Returns
    -------
    dict
        The paths written, by kind.
    """
    from .provenance import code_version

    root = Path(results_dir)
    name = outcome.name
    animations = outcome.animations or {}
    for stem, (frames, fps) in animations.items():
        try:  # before anything is written, so that a bad animation leaves no half-saved set
            _check_frames(frames, fps)
        except ValueError as e:
            raise ValueError(f"animation {stem}: {e}") from None
    version = code_version()
    written: dict[str, list[str]] = {"figures": [], "data": [], "metrics": [], "config": []}
    from ..figures._style import save_figure, tight_bbox

    for stem, fig in (outcome.figures or {}).items():
        bbox = tight_bbox(fig)  # one layout pass for both files
        for ext in ("png", "pdf"):
            path = root / "figures" / f"{stem}.{ext}"
            atomic_write(path, lambda tmp, f=fig, e=ext, b=bbox: save_figure(f, tmp, version, e, b))
            written["figures"].append(str(path))
    for stem, (frames, fps) in animations.items():
        path = root / "figures" / f"{stem}.gif"
        atomic_write(path, lambda tmp, fr=frames, fps=fps: save_gif(fr, tmp, fps))
        written["figures"].append(str(path))
    if outcome.data:
        path = root / "data" / f"{name}.npz"
        atomic_write(path, lambda tmp: save_npz(tmp, outcome.data))
        written["data"].append(str(path))
    for rel, content in (outcome.files or {}).items():
        path = root / rel
        if isinstance(content, bytes):
            atomic_write(path, lambda tmp, c=content: Path(tmp).write_bytes(c))
        else:
            atomic_write(path, lambda tmp, c=content: Path(tmp).write_text(c))
        written["data"].append(str(path))
    _merge_json(root, "metrics.json", name, {**outcome.metrics, "claims": outcome.claims})
    written["metrics"].append(str(root / "metrics.json"))
    if outcome.timings:
        _merge_json(root, "timings.json", name, outcome.timings)
        written["metrics"].append(str(root / "timings.json"))
    if config is not None and not (root / RUN_MARKER).exists():
        from .config import to_yaml

        atomic_write(root / "config.yaml", lambda tmp: Path(tmp).write_text(to_yaml(config)))
        written["config"].append(str(root / "config.yaml"))
    return written


@contextmanager
def uninterrupted():
    """Hold a Ctrl-C (SIGINT) or SIGTERM until the block is done, then raise KeyboardInterrupt.

    For the few steps that must not stop half-way (swapping a results folder, removing a
    working copy). Outside the main thread (where no signal handler can be set) it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = []
    previous = {
        sig: signal.signal(sig, lambda signum, frame: held.append(signum))
        for sig in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if held:
        raise KeyboardInterrupt


class Busy(Exception):
    """Another run holds the results folder (:class:`Hold`)."""


class Hold:
    """The one run that writes ``results_dir`` now: an exclusive lock on ``.<name>.lock``
    beside it, removed when released (the operating system drops the lock of a process that
    dies, however it dies; the next run then takes the file over).

    Taken, it first clears what a killed run left: its working copies (``.<name>.staging-*``)
    and, if it died between the two renames of :func:`commit`, the earlier results it had moved
    aside (``.<name>.old-*``), which go back in place. Use as ``with Hold(path): ...``.

    Raises
    ------
    Busy
        If another process holds it (its pid named).
    OSError
        If the lock file cannot be made there.
    """

    def __init__(self, results_dir: str | os.PathLike):
        final = Path(results_dir).resolve()
        final.parent.mkdir(parents=True, exist_ok=True)
        self.path = final.parent / f".{final.name}.lock"
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
                os.close(fd)
                raise Busy(f"another run (pid {holder or '?'}) is writing to {final}") from None
            try:  # the file locked is still the one at the path (not one a releaser removed)
                if os.stat(self.path).st_ino == os.fstat(fd).st_ino:
                    break
            except FileNotFoundError:
                pass
            os.close(fd)
        self._fd = fd
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        _recover(final)

    def __enter__(self) -> Hold:
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    def release(self) -> None:
        if self._fd is not None:
            try:
                os.unlink(self.path)  # while still locked: a waiting run then makes its own
            except FileNotFoundError:
                pass
            os.close(self._fd)
            self._fd = None


def _recover(final: Path) -> None:
    """Under the lock: remove dead runs' working copies; put back results moved aside."""
    with uninterrupted():
        for left in final.parent.glob(f".{final.name}.staging-*"):
            shutil.rmtree(left, ignore_errors=True)
        aside = sorted(final.parent.glob(f".{final.name}.old-*"), key=lambda p: p.stat().st_mtime)
        if aside and not final.exists():
            os.rename(aside.pop(), final)
        for left in aside:
            shutil.rmtree(left, ignore_errors=True)


def stage(results_dir: str | os.PathLike, copy: bool = True) -> Path:
    """A working copy of ``results_dir`` beside it (empty if there is none yet, or ``copy`` is
    False). Interrupted while copying, it removes the partial copy."""
    final = Path(results_dir).resolve()
    final.parent.mkdir(parents=True, exist_ok=True)
    work = _fresh(final.parent, f".{final.name}.staging-", folder=True)
    try:
        if copy and final.exists():
            shutil.copytree(final, work, dirs_exist_ok=True)
    except BaseException:
        discard(work)
        raise
    return work


def commit(work: str | os.PathLike, results_dir: str | os.PathLike) -> Path:
    """Swap the working copy in for ``results_dir``: two renames, no copy, not stopped half-way
    by a Ctrl-C (held until the swap is done, :func:`uninterrupted`)."""
    work, final = Path(work), Path(results_dir).resolve()
    with uninterrupted():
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
    """Drop a working copy, or keep it under ``keep_as`` (replacing what was there); not
    stopped half-way by a Ctrl-C."""
    work = Path(work)
    with uninterrupted():
        if keep_as is None:
            shutil.rmtree(work, ignore_errors=True)
            return None
        keep = Path(keep_as)
        if keep.exists():
            shutil.rmtree(keep)
        os.rename(work, keep)
    return keep
