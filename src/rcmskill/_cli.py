"""What every ``python -m rcmskill.<command>`` shares: a Ctrl-C (or a SIGTERM) at any moment is
one line and exit status 130, never a traceback, even while the command's own imports load.

Nothing here imports more than the standard library, so that the guard is in place before the
command's modules (NumPy, Hydra, papermill: about a second) are imported.
"""

from __future__ import annotations

import importlib
import signal
import sys

__all__ = ["EXIT_INTERRUPTED", "command", "interrupted"]

#: The exit status of an interrupted command (128 + SIGINT, what shells report).
EXIT_INTERRUPTED = 130


def command(prog: str, module: str, function: str = "main", *args) -> None:
    """Import ``module`` (and the modules its ``PRELOAD`` names), call its ``function(*args)``
    and exit with what it returns.

    A Ctrl-C during the imports takes effect when they are done; a KeyboardInterrupt that
    escapes (the commands handle their own where there is cleanup to do,
    :mod:`rcmskill.pipeline.app`) becomes ``prog: interrupted`` and exit 130.
    """
    hits: list[int] = []
    try:
        # The imports first, with a Ctrl-C only noted: a library may swallow a KeyboardInterrupt
        # raised inside its import (an extension module's init), and the run would go on.
        previous = signal.signal(signal.SIGINT, lambda signum, frame: hits.append(signum))
        signal.signal(signal.SIGTERM, lambda signum, frame: hits.append(signum))
        try:
            mod = importlib.import_module(module)
            for name in getattr(mod, "PRELOAD", ()):
                importlib.import_module(name)
        finally:
            signal.signal(signal.SIGINT, previous)
            # SIGTERM (a cluster's scheduler, ``timeout``, ``kill``) then stops a run the way
            # Ctrl-C does: kernels and workers stopped, the working copy removed, the earlier
            # results unchanged
            signal.signal(signal.SIGTERM, _terminated)
        if hits:
            raise KeyboardInterrupt
        status = getattr(mod, function)(*args)
    except BaseException as e:  # noqa: BLE001 - re-raised unless it is the interrupt
        if isinstance(e, SystemExit) or not interrupted(e):
            raise  # an exit the command chose (its own line said why), or a real error
        print(f"{prog}: interrupted", file=sys.stderr, flush=True)
        sys.exit(EXIT_INTERRUPTED)
    sys.exit(status)


def _terminated(signum, frame) -> None:
    raise KeyboardInterrupt


def interrupted(e: BaseException | None) -> bool:
    """Whether ``e`` is a KeyboardInterrupt or was raised by one: an import can wrap it (Python
    turns an exception in a class body's ``__set_name__`` into a RuntimeError whose cause it
    is)."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False
