"""Where results come from: the code's commit, the machine, the packages, the command.

:func:`code_version` names the code that made a figure (stamped into every PNG and PDF): the
last commit that changed the code (``src/``, ``conf/``, ``notebooks/``, ``pyproject.toml``,
``requirements.txt``), with ``-dirty`` when those paths have uncommitted changes. Committing
results does not change it, so a rerun of committed results is byte-identical.
:func:`record` gathers everything ``provenance.json`` holds.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import re
import subprocess
import sys
from dataclasses import asdict, is_dataclass
from importlib import metadata
from pathlib import Path

__all__ = ["code_version", "config_hash", "git", "package_versions", "record", "requirements"]

_ROOT = Path(__file__).resolve().parents[3]
_CODE = ("src", "conf", "notebooks", "pyproject.toml", "requirements.txt")


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(_ROOT), *args],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


@functools.cache
def git() -> dict:
    """The checkout's state: ``commit`` (HEAD), ``code_commit`` (last commit of the code),
    ``dirty`` (uncommitted changes anywhere) and ``code_dirty`` (in the code's paths); all None
    outside a git checkout (an installed package)."""
    if _git("rev-parse", "--show-toplevel") != str(_ROOT):
        return {"commit": None, "code_commit": None, "dirty": None, "code_dirty": None}
    status = _git("status", "--porcelain") or ""
    code_status = _git("status", "--porcelain", "--", *_CODE) or ""
    return {
        "commit": _git("rev-parse", "HEAD"),
        "code_commit": _git("log", "-1", "--format=%H", "--", *_CODE),
        "dirty": bool(status),
        "code_dirty": bool(code_status),
    }


def code_version() -> str:
    """``rcmskill <version> <code commit>[-dirty]`` (``RCMSKILL_CODE_VERSION`` overrides it: the
    app computes it once and hands it to every notebook)."""
    if os.environ.get("RCMSKILL_CODE_VERSION"):
        return os.environ["RCMSKILL_CODE_VERSION"]
    from .. import __version__

    g = git()
    if g["code_commit"] is None:
        return f"rcmskill {__version__} (not a git checkout)"
    return f"rcmskill {__version__} {g['code_commit'][:12]}{'-dirty' if g['code_dirty'] else ''}"


def requirements() -> list[str]:
    """The package names ``requirements.txt`` lists (the checkout's, or the installed copy's)."""
    for path in (
        _ROOT / "requirements.txt",
        Path(__file__).resolve().parents[1] / "_project" / "requirements.txt",
    ):
        if path.is_file():
            names = []
            for line in path.read_text().splitlines():
                line = line.split("#", 1)[0].strip()
                m = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)", line)
                if m and not line.startswith("-"):
                    names.append(m.group(1))
            return names
    return []


def package_versions() -> dict[str, str | None]:
    """The installed version of every package ``requirements.txt`` names (None if missing)."""
    out = {}
    for name in requirements():
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def config_hash(section) -> str:
    """SHA-256 of a config (or part of it: a dataclass, dict, list or value), as JSON."""
    plain = asdict(section) if is_dataclass(section) else section
    text = json.dumps(plain, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def record(*, argv: list[str], overrides: list[str], started: str, ended: str, notebooks) -> dict:
    """Everything ``provenance.json`` holds.

    Parameters
    ----------
    argv : list of str
        The command line.
    overrides : list of str
        Its Hydra overrides.
    started, ended : str
        ISO 8601 times.
    notebooks : dict
        Per notebook: ``config_hash`` of the sections it read, and its timings.
    """
    return {
        "code": {"version": code_version(), **git()},
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "packages": package_versions(),
        "command": argv,
        "overrides": overrides,
        "started": started,
        "ended": ended,
        "notebooks": notebooks,
    }
