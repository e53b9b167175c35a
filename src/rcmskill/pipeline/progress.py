"""Progress of the long experiments: lines on the app's terminal, or a bar in JupyterLab.

An experiment calls ``progress(done, total)`` as its parallel loop finishes a run
(:mod:`rcmskill.experiments`); :func:`reporter` makes that callable for a ``mode``: ``"terminal"``
(the app's: one line ``[label] done/total runs, elapsed, left`` at most every 10 s or 10 % on
the terminal the app runs in, which is a kernel's inherited standard error), ``"notebook"`` (a
tqdm bar, in JupyterLab), or ``"none"`` (None).
"""

from __future__ import annotations

import sys
import time

__all__ = ["MODES", "Lines", "reporter"]

MODES = ("terminal", "notebook", "none")


class Lines:
    """``[label] done/total runs, elapsed, left`` lines, at most every 10 s or 10 % of the runs."""

    def __init__(self, label: str):
        self.label, self.t0, self._shown = label, time.perf_counter(), (0.0, 0)

    def __call__(self, done: int, total: int) -> None:
        elapsed = time.perf_counter() - self.t0
        last_t, last_n = self._shown
        if done < total and elapsed - last_t < 10 and done - last_n < total / 10:
            return
        self._shown = (elapsed, done)
        left = elapsed / max(done, 1) * (total - done)
        print(
            f"[{self.label}] {done}/{total} runs, {elapsed:.0f} s elapsed, ~{left:.0f} s left",
            file=sys.__stderr__,
            flush=True,
        )


class _Bar:
    """A tqdm bar that follows ``progress(done, total)``."""

    def __init__(self, label: str):
        self.label, self.bar = label, None

    def __call__(self, done: int, total: int) -> None:
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, desc=self.label)
        self.bar.update(done - self.bar.n)
        if done >= total:
            self.bar.close()


def reporter(mode: str, label: str):
    """The ``progress(done, total)`` callable of ``mode`` (None for ``"none"``)."""
    if mode not in MODES:
        raise ValueError(f"progress must be one of {MODES}, got {mode!r}")
    if mode == "terminal":
        return Lines(label)
    if mode == "notebook":
        return _Bar(label)
    return None
