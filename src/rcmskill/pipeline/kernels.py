"""Running notebooks with papermill, a few at a time, each in a kernel this process owns.

Each notebook gets its own :class:`jupyter_client.KernelManager` (handed to papermill), so that
an interrupt (Ctrl-C) can cancel the queued notebooks and kill the running kernels at once
instead of letting them run to the end. The kernels run in sessions of their own (a terminal's
Ctrl-C reaches this process only), so on an interrupt this process kills each kernel's process
group: the kernel and whatever it started (joblib's workers). The notebooks run in daemon
threads, and an interrupt does not wait for a thread stuck on a dead kernel's socket (the
blocking client polls it without a timeout). Executed copies keep no timing metadata and no
paths of this machine, so the same config gives the same executed notebooks.
"""

from __future__ import annotations

import logging
import os
import queue
import signal
import threading
import time
from pathlib import Path

__all__ = ["Interrupted", "NotebookRunner", "scrub"]

#: papermill's per-notebook and per-cell metadata that differs from run to run.
_TIMING = [
    f"{where}.papermill.{key}"
    for where in ("metadata", "cell.metadata")
    for key in ("start_time", "end_time", "duration")
] + ["cell.metadata.execution"]


class Interrupted(Exception):
    """The run was interrupted (Ctrl-C) and its notebooks stopped."""


def scrub(path: Path, replacements: dict[str, str]) -> None:
    """Rewrite an executed notebook: this machine's paths replaced, and with nbstripout (outputs
    kept) the timing metadata removed and the cell ids numbered (papermill draws random ones)."""
    import nbformat
    from nbstripout import strip_output

    if not path.exists():
        return
    text = path.read_text()
    for old, new in replacements.items():
        text = text.replace(old, new)
    nb = nbformat.reads(text, as_version=nbformat.NO_CONVERT)
    strip_output(nb, keep_output=True, keep_count=True, keep_id=False, extra_keys=_TIMING)
    path.write_text(nbformat.writes(nb) + "\n")


class NotebookRunner:
    """Execute notebooks ``n_workers`` at a time.

    Parameters
    ----------
    n_workers : int
    log : callable
        Prints one progress line (``log(text)``).
    quiet : bool
        Start the kernels with ``--log-level=ERROR`` (no transport warning).
    """

    def __init__(self, n_workers: int, log, *, quiet: bool):
        self.n_workers, self.log, self.quiet = int(n_workers), log, quiet
        self._kernels: dict[str, object] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        #: Wall seconds of each notebook that ran.
        self.times: dict[str, float] = {}

    def _one(self, i: int, n: int, name: str, source: Path, output: Path, params: dict):
        import papermill
        from jupyter_client.manager import KernelManager

        if self._stop.is_set():
            return name, "cancelled"
        km = KernelManager(kernel_name="python3")
        with self._lock:
            self._kernels[name] = km
        t0 = time.perf_counter()
        # the terminal's progress lines (written to the kernel's inherited standard error) stay
        # on the terminal: ipykernel would copy that descriptor's output into the executed
        # notebook, whose bytes would then depend on how fast the run went
        extra = ["--IPKernelApp.capture_fd_output=False"]
        if self.quiet:
            extra.append("--log-level=ERROR")
        try:
            papermill.execute_notebook(
                str(source),
                str(output),
                parameters=params,
                kernel_name="python3",
                # no cwd: papermill would chdir the whole process, and two notebooks running at
                # once would leave it in the wrong folder; the kernels start in the launch folder
                progress_bar=False,
                km=km,
                extra_arguments=extra,
            )
        except papermill.PapermillExecutionError as e:
            if self._stop.is_set():
                return name, "cancelled"
            self.log(f"[{i}/{n}] {source.name} FAILED after {time.perf_counter() - t0:.1f} s")
            return name, e
        except Exception as e:  # a dead kernel after an interrupt, or a kernel that never started
            if self._stop.is_set():
                return name, "cancelled"
            self.log(f"[{i}/{n}] {source.name} FAILED after {time.perf_counter() - t0:.1f} s")
            return name, e
        finally:
            with self._lock:
                self._kernels.pop(name, None)
            try:
                if km.has_kernel:
                    km.shutdown_kernel(now=True)
            except Exception:  # noqa: BLE001 - already gone
                pass
        self.times[name] = time.perf_counter() - t0
        self.log(f"[{i}/{n}] {source.name} done in {self.times[name]:.1f} s")
        return name, None

    def _kill_kernels(self) -> None:
        """SIGKILL every running kernel's process group (the kernel and its children)."""
        with self._lock:
            kernels = list(self._kernels.values())
        for km in kernels:
            pgid = getattr(getattr(km, "provisioner", None), "pgid", None)
            try:
                if pgid:
                    os.killpg(pgid, signal.SIGKILL)
                elif km.has_kernel:
                    km.shutdown_kernel(now=True)
            except (OSError, RuntimeError):  # already gone
                pass

    def run(self, jobs: list[tuple[str, Path, Path, dict]]) -> dict[str, object]:
        """Run ``jobs`` = [(name, source, output, parameters)]; returns {name: error or None}.

        Raises
        ------
        Interrupted
            On Ctrl-C: queued notebooks are cancelled and running kernels killed first; returns
            within :data:`STOP_WAIT` seconds of the interrupt.
        """
        logging.getLogger("papermill").setLevel(logging.WARNING)
        logging.getLogger("traitlets").setLevel(logging.ERROR)
        n = len(jobs)
        todo: queue.Queue = queue.Queue()
        for i, job in enumerate(jobs, start=1):
            todo.put((i, job))
        out: dict[str, object] = {}

        def worker() -> None:
            while not self._stop.is_set():
                try:
                    i, job = todo.get_nowait()
                except queue.Empty:
                    return
                try:
                    name, result = self._one(i, n, *job)
                except Exception as e:  # noqa: BLE001 - e.g. its progress line could not be
                    name, result = job[0], e  # printed: the job counts as failed, not as absent
                out[name] = result

        threads = [
            threading.Thread(target=worker, name=f"notebooks-{k}", daemon=True)
            for k in range(max(1, min(self.n_workers, n)))
        ]
        try:  # from the first line on: an interrupt at any moment stops what has started
            for i, (_, source, _, _) in enumerate(jobs, start=1):
                self.log(f"[{i}/{n}] {source.name} queued")
            for t in threads:
                t.start()
            for t in threads:
                while t.is_alive():
                    t.join(timeout=0.2)  # a short wait: Ctrl-C is delivered between them
        except KeyboardInterrupt:
            self._stop.set()
            # what papermill and jupyter_client log about the kernels killed below is noise now
            logging.disable(logging.CRITICAL)
            deadline = time.monotonic() + STOP_WAIT
            while time.monotonic() < deadline and any(t.is_alive() for t in threads):
                self._kill_kernels()  # again: a kernel may have started since
                for t in threads:
                    if t.ident is not None:  # started
                        t.join(timeout=0.1)
            self._kill_kernels()
            raise Interrupted from None
        return {name: out.get(name, RuntimeError("it did not run")) for name, _, _, _ in jobs}


#: Seconds an interrupted run waits for its notebook threads to see their kernels die.
STOP_WAIT = 3.0
