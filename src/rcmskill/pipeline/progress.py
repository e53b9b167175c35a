"""Progress of the long experiments: lines on the app's terminal, or a bar in JupyterLab.

An experiment calls ``progress(done, total)`` as its parallel loop finishes a run
(:mod:`rcmskill.experiments`); :func:`reporter` makes that callable for a ``mode``: ``"terminal"``
(the app's: one line ``[label] done/total runs, elapsed, left`` at most every 10 s or 10 % on
the terminal the app runs in, which is a kernel's inherited standard error), ``"notebook"`` (a
tqdm bar, in JupyterLab), or ``"none"`` (None).

Every line goes through :func:`say`: a reader that went away (``| head``, a closed pager or
terminal) silences the lines still to come, and the run goes on to write its results.
"""

from __future__ import annotations

import os
import sys
import time

__all__ = ["MODES", "Lines", "reporter", "say"]

MODES = ("terminal", "notebook", "none")


def say(text: str, stream=None) -> None:
    """Print one line to ``stream`` (standard output by default), flushed.

    A closed pipe (``BrokenPipeError``) does not stop the caller: the stream's file
    descriptor is pointed at the null device, so this line, the ones after it and the
    interpreter's last flush go nowhere instead of raising.
    """
    stream = sys.stdout if stream is None else stream
    try:
        print(text, file=stream, flush=True)
    except BrokenPipeError:
        _silence(stream)


def _silence(stream) -> None:
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, stream.fileno())
        finally:
            os.close(null)
    except (OSError, ValueError, AttributeError):  # not a file: nothing more to stop
        pass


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
        say(
            f"[{self.label}] {done}/{total} runs, {elapsed:.0f} s elapsed, ~{left:.0f} s left",
            sys.__stderr__,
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
