"""What every ``python -m rcmskill.<command>`` shares: a Ctrl-C at any moment is one line and
exit status 130, never a traceback, even while the command's own imports load.

Nothing here imports more than the standard library, so that the guard is in place before the
command's modules (NumPy, Hydra, papermill: about a second) are imported.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["EXIT_INTERRUPTED", "command"]

#: The exit status of an interrupted command (128 + SIGINT, what shells report).
EXIT_INTERRUPTED = 130


def command(prog: str, module: str, function: str = "main", *args) -> None:
    """Import ``module``, call its ``function(*args)`` and exit with what it returns.

    A KeyboardInterrupt that escapes (the commands handle their own where there is cleanup to
    do, :mod:`rcmskill.pipeline.app`) becomes ``prog: interrupted`` and exit 130.
    """
    try:
        status = getattr(importlib.import_module(module), function)(*args)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr, flush=True)
        sys.exit(EXIT_INTERRUPTED)
    sys.exit(status)
