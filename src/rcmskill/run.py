"""``python -m rcmskill.run NAME[,NAME...] [overrides]``: experiments without a kernel.

The same Hydra app and config as ``python -m rcmskill.reproduce``; it calls each experiment
function (:data:`rcmskill.experiments.EXPERIMENTS`) in this process and writes the same results
files (no executed notebooks), which makes it the runner for sweeps and clusters::

    python -m rcmskill.run pi2_new_rcm seed=3
    python -m rcmskill.run pi2_new_rcm -m seed='range(100,116)' hydra/launcher=joblib
"""

from __future__ import annotations

import sys

__all__ = ["main"]

#: What the command imports before it runs (:func:`rcmskill._cli.command`).
PRELOAD = ("rcmskill.pipeline.app", "hydra")


def main(argv: list[str] | None = None) -> None:
    """Parse ``NAME[,NAME...]`` off the front of the arguments, then run the Hydra app."""
    from .experiments import EXPERIMENTS as NOTEBOOKS
    from .pipeline.app import entry

    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0].startswith("-") or "=" in args[0]:
        if any(a in ("--help", "-h", "--hydra-help") for a in args):
            return entry("rcmskill.run", "direct", args)
        sys.exit(
            "rcmskill.run: name the experiment(s) first: python -m rcmskill.run NAME[,NAME...] "
            f"[key=value ...]; NAME is one of {list(NOTEBOOKS)}"
        )
    names = args.pop(0).split(",")
    unknown = [n for n in names if n not in NOTEBOOKS]
    if unknown:
        sys.exit(f"rcmskill.run: unknown experiment(s) {unknown}; choose from {list(NOTEBOOKS)}")
    if any(a.startswith("notebooks=") for a in args):
        sys.exit("rcmskill.run: name the experiments first, not with notebooks=")
    entry("rcmskill.run", "direct", [*args, f"notebooks=[{','.join(names)}]"])


if __name__ == "__main__":
    from ._cli import command

    command("rcmskill.run", "rcmskill.run")
