"""A run's memo of shared intermediate results, so that notebooks of one run compute each once.

The skill (EM) is needed by every notebook and the new-RCM path by three; inside one
``python -m rcmskill.reproduce`` the app hands every notebook the same cache folder, and the
first notebook to need an entry computes it while the others wait for it (a file lock per
entry). An entry is keyed by the SHA-256 of the config sections it depends on, and it holds
float64 arrays exactly, so a notebook that reads it gets the numbers it would have computed.
Without a folder (a notebook opened in JupyterLab) nothing is cached.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path

__all__ = ["Cache", "key"]


def key(*parts) -> str:
    """A stable hash of plain parts (dicts, lists, numbers, strings)."""
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


class Cache:
    """Entries of one run, in ``folder`` (None: no caching).

    Parameters
    ----------
    folder : str, Path or None
    """

    def __init__(self, folder: str | os.PathLike | None):
        self.folder = None if folder is None else Path(folder)

    def peek(self, kind: str, digest: str, load):
        """The entry ``kind``-``digest`` if this run computed it, else None (nothing computed)."""
        if self.folder is None:
            return None
        path = self.folder / f"{kind}-{digest}"
        with open(self.folder / f"{kind}-{digest}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                return load(path) if path.exists() else None
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)

    def get(self, kind: str, digest: str, compute: Callable[[], object], dump, load):
        """The entry ``kind``-``digest``: read it, or compute and write it.

        Parameters
        ----------
        kind, digest : str
            Name and key of the entry.
        compute : callable
            Makes the value where there is no entry.
        dump : callable
            ``dump(value, path)`` writes it.
        load : callable
            ``load(path)`` reads it back, exactly.
        """
        if self.folder is None:
            return compute()
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / f"{kind}-{digest}"
        with open(self.folder / f"{kind}-{digest}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # a notebook beside this one may be computing it
            try:
                if path.exists():
                    return load(path)
                value = compute()
                tmp = path.with_name(path.name + ".tmp")
                dump(value, tmp)
                os.replace(tmp, path)
                return value
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
