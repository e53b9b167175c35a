"""Ctrl-C at any moment of ``python -m rcmskill.reproduce`` and ``python -m rcmskill.run``: one
line, exit 130 within 10 s, no process and no staging folder left, the earlier results unchanged.

The signal goes to the command's process group, as a terminal's Ctrl-C does. Every process the
command starts (kernels, joblib's workers) inherits a marker in its environment, so that the
test can find any that survive, whatever session or process group they moved to.
"""

from __future__ import annotations

import hashlib
import os
import re
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

#: The longest an interrupted command may take to exit (the issue's bound).
STOP_WITHIN = 10.0


def digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def survivors(mark: str) -> list[int]:
    """Processes whose environment holds ``mark``: what the command started and left."""
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            if mark.encode() in (proc / "environ").read_bytes():
                found.append(int(proc.name))
        except OSError:  # gone, or not ours to read
            continue
    return found


@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """A results folder written before the interrupted run (one cheap experiment, whose
    settings no run below changes)."""
    cwd = tmp_path_factory.mktemp("earlier")
    subprocess.run(
        [sys.executable, "-m", "rcmskill.run", "gmm_basis", "paths.results=r"],
        cwd=cwd,
        check=True,
        capture_output=True,
    )
    return cwd / "r"


def interrupt(tmp_path, earlier, command, args, until, *, count=1, term=False):
    """Start ``command`` into a copy of ``earlier``; SIGINT its group once ``count`` lines of
    its output matched ``until`` (with ``term``, SIGTERM to the command's process alone, as
    ``timeout`` or ``kill`` sends it); return (status, seconds to exit, its output)."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(earlier, results)
    before = digest(results)
    mark = f"rcmskill-test-{uuid.uuid4().hex}"
    env = {**os.environ, "RCMSKILL_TEST_MARK": mark, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", command, *args, "paths.results=results"],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    seen, lines = 0, []
    for line in proc.stdout:
        lines.append(line)
        seen += until(line)
        if seen >= count:
            break
    else:
        pytest.fail(f"the run ended before the moment to interrupt:\n{''.join(lines[-20:])}")
    t0 = time.perf_counter()
    if term:
        os.kill(proc.pid, signal.SIGTERM)
    else:
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal sends
    try:
        rest, _ = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail("the run did not stop within 60 s of Ctrl-C")
    took = time.perf_counter() - t0
    time.sleep(0.5)  # a killed process leaves /proc at once; give the kernel a moment
    left = survivors(mark)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left, f"processes left after Ctrl-C: {left}"
    assert digest(results) == before, "the earlier results changed"
    assert not list(tmp_path.glob(".results.*")), list(tmp_path.glob(".results.*"))
    return proc.returncode, took, rest


def one_line(rest: str, prog: str) -> None:
    assert "Traceback" not in rest, rest[-3000:]
    after = rest.strip().splitlines()
    assert after and after[-1].startswith(f"{prog}: interrupted"), rest[-2000:]
    # nothing but the run's own progress lines besides the one that says so
    assert all(line.startswith("[") for line in after[:-1]), after


@pytest.mark.parametrize(
    ("moment", "args", "until", "count"),
    [
        # the kernels starting: the last notebook queued, nothing run yet
        ("kernels starting", ["profile=quick", "jobs=2"], lambda s: "8/8] 08" in s, 1),
        # a cell running in the second notebook, the third queued
        (
            "cells running",
            ["profile=quick", "jobs=1", "notebooks=[gmm_basis,gmr_regression,pi2_original_rcm]"],
            lambda s: "done in" in s,
            1,
        ),
        # the paper profile inside both long notebooks' joblib loops at once
        (
            "inside learners' and rcm_map's parallel loops",
            ["notebooks=[learners,rcm_map]", "jobs=2"],
            lambda s: s.startswith(("[learners] ", "[rcm_map] ")) and " runs, " in s,
            2,
        ),
    ],
)
def test_ctrl_c_stops_the_notebooks_at_any_moment(tmp_path, earlier, moment, args, until, count):
    status, took, rest = interrupt(
        tmp_path, earlier, "rcmskill.reproduce", args, until, count=count
    )
    assert status == 130, rest[-2000:]
    assert took < STOP_WITHIN, f"{moment}: {took:.1f} s"
    one_line(rest, "rcmskill.reproduce")
    assert "done in" not in rest  # no queued notebook ran after the signal


@pytest.mark.parametrize("name", ["learners", "rcm_map"])
def test_ctrl_c_stops_the_kernel_free_runner_inside_its_parallel_loop(tmp_path, earlier, name):
    status, took, rest = interrupt(
        tmp_path,
        earlier,
        "rcmskill.run",
        [name],
        lambda s: s.startswith(f"[{name}] ") and " runs, " in s,
    )
    assert status == 130 and took < STOP_WITHIN, (status, took, rest[-2000:])
    one_line(rest, "rcmskill.run")


@pytest.mark.parametrize(
    ("command", "args", "until"),
    [
        ("rcmskill.reproduce", ["profile=quick", "notebooks=[gmm_basis,learners]"], "queued"),
        ("rcmskill.run", ["learners"], "[learners] "),
    ],
)
def test_a_sigterm_stops_a_run_as_ctrl_c_does(tmp_path, earlier, command, args, until):
    """A cluster's scheduler or ``timeout`` sends SIGTERM, to the command alone: its kernels
    and workers stop too, its working copy goes (before, it was left behind, full size, and
    no later run removed it), the earlier results stay."""
    status, took, rest = interrupt(
        tmp_path, earlier, command, args, lambda s: until in s, term=True
    )
    assert status == 130 and took < STOP_WITHIN, (status, took, rest[-2000:])
    one_line(rest, command)


@pytest.mark.parametrize("delay", [0.05, 0.2, 0.5, 1.0])
def test_ctrl_c_while_the_command_starts_is_one_line(tmp_path, delay):
    """Before the app's own handling is in place (imports, Hydra composing the config). A
    Ctrl-C inside the imports is noted and taken when they are done (a library can swallow a
    KeyboardInterrupt raised in an extension's init, and the run would go on: seen at 0.2 s)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "rcmskill.reproduce", "profile=quick", "paths.results=r"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    time.sleep(delay)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    if proc.returncode == -signal.SIGINT:
        # the signal came before the command's guard was in place (Python starting, runpy
        # importing the package, the module's first lines, the guard's own module importing
        # the standard library): killed by it (a shell shows 130), perhaps with Python's own
        # traceback, but from no frame the guard covers (its function, the command's modules)
        assert not re.search(r'rcmskill/_cli\.py", line \d+, in (?!<module>)', err), err
        assert "rcmskill/pipeline" not in err, err
    else:
        assert proc.returncode == 130, err
        assert "Traceback" not in err and len(err.strip().splitlines()) <= 1, err
    assert not (tmp_path / "r").exists() and not list(tmp_path.glob(".r.*"))


def test_the_parallel_loops_workers_leave_ctrl_c_to_the_parent():
    """The terminal's Ctrl-C reaches every process of its group: the loops' workers ignore it
    (the parent stops them), so none prints a traceback from wherever it was."""
    from joblib import delayed

    from rcmskill.experiments._common import parallel

    seen = list(parallel(2)(delayed(signal.getsignal)(signal.SIGINT) for _ in range(4)))
    assert seen == [signal.SIG_IGN] * 4


def test_a_parallel_loop_stopped_early_adds_nothing_to_the_one_line():
    """A Ctrl-C in a loop's body closes joblib's generator early, and joblib warns about the
    tasks it dropped: that warning is not shown (the run's own line says it stopped)."""
    import warnings

    from joblib import delayed

    from rcmskill.experiments._common import parallel

    with warnings.catch_warnings(record=True) as shown:
        warnings.simplefilter("always")
        with pytest.raises(KeyboardInterrupt):
            for _ in parallel(2)(delayed(time.sleep)(0.1 * i) for i in range(6)):
                raise KeyboardInterrupt
        warnings.warn("a warning of the caller's own is still shown", stacklevel=1)
    assert [str(w.message) for w in shown] == ["a warning of the caller's own is still shown"]


def test_an_interrupt_wrapped_by_an_import_is_still_the_interrupt():
    """Python wraps an exception raised in a class body's ``__set_name__`` (Hydra's config
    dataclasses, while the command imports) in a RuntimeError: it is still a Ctrl-C."""
    from rcmskill._cli import interrupted

    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as k:
            raise RuntimeError("Error calling __set_name__") from k
    except RuntimeError as e:
        assert interrupted(e)
    assert not interrupted(RuntimeError("a real error"))
    loop = ValueError("loop")
    loop.__context__ = loop
    assert not interrupted(loop)
