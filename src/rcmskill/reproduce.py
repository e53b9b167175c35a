"""``python -m rcmskill.reproduce``: every paper figure from one command (a Hydra app).

It composes ``conf/`` (structured: a misspelt key fails at once), checks every setting, the
geometry and any demonstration files, runs the selected notebooks with papermill (``jobs`` at a
time, each in its own kernel) into a working copy of ``paths.results``, and swaps it in when
all of them have run (:mod:`rcmskill.pipeline.app` says how a partial rerun, a failure, an
interrupt and a missed claim behave).

Examples::

    python -m rcmskill.reproduce                              # all figures, paper profile
    python -m rcmskill.reproduce profile=quick notebooks=[pi2_new_rcm]
    python -m rcmskill.reproduce seed=3 paths.results=results-seed3
    python -m rcmskill.reproduce -m seed=0,1,2 hydra/launcher=joblib
"""

from __future__ import annotations

__all__ = ["main"]

#: What the command imports before it runs (:func:`rcmskill._cli.command`).
PRELOAD = ("rcmskill.pipeline.app", "hydra")


def main(argv: list[str] | None = None) -> None:
    """Run the Hydra app on ``argv`` (default: the command line)."""
    from .pipeline.app import entry

    entry("rcmskill.reproduce", "notebooks", argv)


if __name__ == "__main__":
    from ._cli import command

    command("rcmskill.reproduce", "rcmskill.reproduce")
