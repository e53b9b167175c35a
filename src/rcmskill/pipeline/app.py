"""The app behind ``python -m rcmskill.reproduce`` (notebooks) and ``python -m rcmskill.run``.

One run, one results folder:

1. The composed config is typed and checked first (:func:`rcmskill.pipeline.validate.check`): a bad
key
   or value fails naming it, before anything is written.
2. A run of every notebook the folder holds (or of a new folder) writes a fresh working copy. A
   run of only some notebooks merges into the existing folder only if the folder's
   ``config.yaml`` agrees on every section the other notebooks read; otherwise it refuses and
   says why and how to proceed. ``config.yaml`` therefore always describes every file.
3. The notebooks run (papermill, ``jobs`` at a time) or the experiments run in this process
   (``rcmskill.run``), into the working copy, which is swapped in when all have run:
   a failure or an interrupt leaves the earlier results as they were.
4. ``provenance.json`` records the code, the machine, the packages, the command and the times.
5. Every claim is checked: a miss prints one line and the exit status is 3 (unless
   ``allow_failed_claims=true``); a failure is status 1; an interrupt 130.

In a multirun (``-m``) every job succeeds or fails on its own: a failed job leaves
``FAILED.json`` (its number, overrides and error) in its folder, the others complete, and the
sweep's exit status says that one failed.
"""

from __future__ import annotations

import datetime as _dt
import json
import shutil
import sys
import time
import traceback
from pathlib import Path

from .._cli import EXIT_INTERRUPTED
from ..experiments import EXPERIMENTS, LONG, NOTEBOOKS
from ..experiments import sections as experiment_sections
from . import results as res
from .progress import say

__all__ = [
    "EXIT_CLAIMS",
    "EXIT_ERROR",
    "EXIT_INTERRUPTED",
    "Refused",
    "SweepReport",
    "main",
    "merge_conflicts",
    "notebook_dir",
]

EXIT_ERROR, EXIT_CLAIMS = 1, 3
#: Keys that say how to run, not what is computed.
RUN_KEYS = ("notebooks", "jobs", "paths", "log_level", "allow_failed_claims")
#: What a results folder holds that no run of the app made (kept across runs, never checked):
#: JupyterLab's results, the seed sweep's summary, the benchmark's rows.
KEPT = ("interactive", "seeds", "bench.json")
#: What a run writes into its folder (a folder holding anything else is not one of its own).
WRITTEN = (
    "config.yaml",
    "provenance.json",
    "timings.json",
    "metrics.json",
    "data",
    "figures",
    "notebooks",
    "export",
    "traceback",
)
#: The parameters the app gives every notebook: the run's Hydra overrides, where to write, the
#: run's cache, how to show progress.
PARAMETERS = ("overrides", "results_dir", "cache_dir", "progress")

#: Wall seconds of each experiment of the current run.
_TIMES: dict[str, float] = {}
#: Failures of multirun jobs seen in this process (the basic launcher runs jobs here).
_SWEEP: dict = {"failed": [], "claims": []}


class Refused(Exception):
    """A run that cannot start (bad setting, inconsistent folder): the message says why."""


def notebook_dir(cfg) -> Path:
    """The folder of the notebooks: ``paths.notebooks``, the checkout's or the installed copy's."""
    if cfg.paths.notebooks:
        return Path(cfg.paths.notebooks).resolve()
    here = Path(__file__).resolve().parents[1]
    checkout = here.parents[1] / "notebooks"
    if checkout.is_dir() and (here.parents[1] / "conf" / "config.yaml").is_file():
        return checkout
    return here / "_project" / "notebooks"


def _plan(cfg, names: list[str]) -> list[tuple[str, Path]]:
    """The notebooks to run; each must declare exactly the parameters the app injects."""
    import logging

    import papermill

    logging.getLogger("papermill").setLevel(logging.WARNING)
    folder = notebook_dir(cfg)
    out = []
    for name in names:
        path = folder / f"{NOTEBOOKS[name]}.ipynb"
        if not path.exists():
            where = "paths.notebooks" if cfg.paths.notebooks is not None else "the package"
            raise Refused(
                f"{where}: no notebook {path.name} for {name} in {_shown(folder)}"
                + ("" if folder.is_dir() else " (no such folder)")
            )
        declared = set(papermill.inspect_notebook(str(path)))
        want = set(PARAMETERS)
        if declared != want:
            raise Refused(
                f"{path.name}: its parameters cell declares {sorted(declared)}, the app injects "
                f"{sorted(want)}; extra: {sorted(declared - want)}, missing: "
                f"{sorted(want - declared)}"
            )
        out.append((name, path))
    return out


def _results_path(cfg) -> Path:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    path = Path(cfg.paths.results)
    if path.is_absolute():
        return path
    try:
        hc = HydraConfig.get()
        if hc.mode == RunMode.MULTIRUN:  # each job writes into its own folder
            return Path(hc.runtime.output_dir) / path
    except ValueError:  # not under Hydra
        pass
    return Path.cwd() / path


def _check_folder(final: Path, value) -> None:
    """Refuse a results path that cannot be a folder, naming the key, before anything runs."""
    here = Path.cwd().resolve()
    if final.resolve() == here or final.resolve() in here.parents:
        raise Refused(
            f"paths.results={value} is the folder this command runs in, or holds it: a run "
            "replaces its results folder; choose a folder inside it"
        )
    if final.exists() and not final.is_dir():
        raise Refused(f"paths.results={value} is a file ({_shown(final)}), not a folder")
    for above in final.parents:
        if above.exists():
            if not above.is_dir():
                raise Refused(
                    f"paths.results={value} cannot be a folder: {_shown(above)} is a file"
                )
            break
    if not final.is_dir():
        return
    content = [p for p in final.iterdir() if p.name not in KEPT and not p.name.startswith(".")]
    foreign = sorted(p.name for p in content if p.name not in WRITTEN)
    ours = (final / "config.yaml").is_file() and (final / "provenance.json").is_file()
    if content and (foreign or not ours):
        what = (
            f"files a run does not write ({', '.join(foreign[:5])}"
            f"{', ...' if len(foreign) > 5 else ''})"
            if foreign
            else "no config.yaml and provenance.json of a run"
        )
        raise Refused(
            f"{_shown(final)} holds {what}: it is not a results folder of this app, and a run "
            "would replace it; choose another folder (paths.results=...) or move it away"
        )


def _unwritable(value, e: OSError) -> Refused:
    where = f" ({e.filename})" if e.filename else ""
    return Refused(f"paths.results={value}: cannot write there: {e.strerror or e}{where}")


def _shown(path: Path) -> str:
    """``path`` relative to the launch directory where it lies inside it."""
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def merge_conflicts(old: dict, new: dict, selected: list[str]) -> list[str]:
    """The sections where a partial run's config differs from the folder's, and which matter.

    Parameters
    ----------
    old, new : dict
        The folder's ``config.yaml`` and this run's config, as plain containers.
    selected : list of str
        The notebooks this run reruns.

    Returns
    -------
    list of str
        The top-level keys read by a notebook of the folder that this run does not rerun (and
        ``profile``) on which the two configs differ: merging would leave that notebook's files
        described by a config that did not make them.
    """
    others = [n for n in old.get("notebooks", []) if n in EXPERIMENTS and n not in selected]
    shared = {"profile"}.union(*(experiment_sections(n) for n in others))
    return [k for k in sorted(shared) if old.get(k) != new.get(k)]


def _describe(old: dict, new: dict, keys: list[str]) -> str:
    parts = []
    for k in keys:
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            sub = [s for s in sorted(set(a) | set(b)) if a.get(s) != b.get(s)]
            parts += [f"{k}.{s}: {b.get(s)!r} here, {a.get(s)!r} there" for s in sub[:3]]
        else:
            parts.append(f"{k}: {b!r} here, {a!r} there")
    return "; ".join(parts)


def _prepare(final: Path, plain: dict, names: list[str]) -> tuple[Path, dict | None]:
    """The working copy: fresh, or a copy of the folder to merge into (checked)."""
    old = None
    if final.exists():
        config = final / "config.yaml"
        if config.exists():
            import yaml

            old = yaml.safe_load(config.read_text()) or {}
    if old is not None and not set(old.get("notebooks", [])) <= set(names):
        keys = merge_conflicts(old, plain, names)
        if keys:
            raise Refused(
                f"{_shown(final)} holds a run whose other notebooks "
                f"({', '.join(n for n in old.get('notebooks', []) if n not in names)}) read "
                f"settings this run changes ({_describe(old, plain, keys)}): their files would "
                "come from another config. Run them too (leave `notebooks` at its default), "
                f"write elsewhere (paths.results=...), or remove {_shown(final)} first"
            )
        return res.stage(final), old
    work = res.stage(final, copy=False)
    for keep in KEPT:
        if (final / keep).is_dir():
            shutil.copytree(final / keep, work / keep)
        elif (final / keep).is_file():
            shutil.copy2(final / keep, work / keep)
    return work, None


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def _overrides(computing: bool = False) -> list[str]:
    """The run's Hydra overrides (the command line's, a multirun job's values included).

    With ``computing``, only those that change what is computed, sorted: not how to run
    (:data:`RUN_KEYS`) nor Hydra's own, so that a notebook run with the same config is given
    the same parameters (and its executed copy is the same file) whatever else the command said.
    """
    from hydra.core.hydra_config import HydraConfig

    try:
        overrides = list(HydraConfig.get().overrides.task)
    except ValueError:  # not under Hydra
        return []
    if not computing:
        return overrides

    def section(override: str) -> str:
        return override.split("=", 1)[0].lstrip("+~").split(".")[0].split("/")[0]

    return sorted(o for o in overrides if section(o) not in (*RUN_KEYS, "hydra"))


def _execute_notebooks(cfg, names, work: Path, final: Path, log) -> dict:
    from .kernels import NotebookRunner, scrub

    planned = _plan(cfg, names)
    overrides = _overrides(computing=True)
    (work / "notebooks").mkdir(parents=True, exist_ok=True)
    jobs = []
    for name, path in planned:
        params = {
            "overrides": overrides,
            "results_dir": str(work),
            "cache_dir": str(work / ".cache"),
            "progress": "terminal",
        }
        jobs.append((name, path, work / "notebooks" / path.name, params))
    runner = NotebookRunner(cfg.jobs, log, quiet=cfg.log_level == "warning")
    outcome = runner.run(jobs)
    _TIMES.update(runner.times)
    root = str(Path(__file__).resolve().parents[3]) + "/"
    for _, _, output, _ in jobs:
        scrub(output, {str(work): _shown(final), root: ""})
    return outcome


def _execute_direct(cfg, names, work: Path, log) -> dict:
    from .. import experiments
    from .environment import single_threaded
    from .progress import reporter

    single_threaded()
    import warnings

    # what joblib says of the tasks an interrupt cancelled: the app's one line says it
    warnings.filterwarnings("ignore", message=r"\d+ tasks which were still being processed")
    out = {}
    for i, name in enumerate(names, start=1):
        t0 = time.perf_counter()
        log(f"[{i}/{len(names)}] {name} running")
        try:
            progress = reporter("terminal", name) if name in LONG else None
            outcome = experiments.run(name, cfg, cache=work / ".cache", progress=progress)
            res.save(work, outcome)
        except Exception as e:  # reported with its traceback, as a notebook's failure would be
            log(f"[{i}/{len(names)}] {name} FAILED after {time.perf_counter() - t0:.1f} s")
            out[name] = e
            (work / "traceback").mkdir(exist_ok=True)
            (work / "traceback" / f"{name}.txt").write_text(traceback.format_exc())
            continue
        if name in NOTEBOOKS:  # an executed notebook of an earlier run
            (work / "notebooks" / f"{NOTEBOOKS[name]}.ipynb").unlink(missing_ok=True)
        _TIMES[name] = time.perf_counter() - t0
        log(f"[{i}/{len(names)}] {name} done in {_TIMES[name]:.1f} s")
        out[name] = None
    return out


def _command() -> list[str]:
    """The command line as typed: ``python -m rcmskill.run NAME ...``."""
    orig = list(getattr(sys, "orig_argv", sys.argv))
    if "-m" in orig:
        return ["python", *orig[orig.index("-m") :]]
    return [Path(orig[0]).name, *orig[1:]]


def _provenance(
    work: Path, cfg, names, old_provenance: dict, started: str, timings: dict, wall: float
) -> None:
    from .config import to_plain
    from .provenance import config_hash, record

    plain = to_plain(cfg)
    notebooks = dict(old_provenance.get("notebooks", {}))
    for name in names:
        sections = experiment_sections(name)
        notebooks[name] = {
            "config_hash": config_hash({k: plain[k] for k in sections}),
            "sections": list(sections),
            "wall_s": round(timings.get(name, float("nan")), 2),
        }
    overrides = _overrides()
    prov = record(
        argv=_command(),
        overrides=overrides,
        started=started,
        ended=_now(),
        notebooks=notebooks,
    )
    prov["wall_s"] = round(wall, 2)
    (work / "provenance.json").write_text(json.dumps(prov, indent=2, sort_keys=True) + "\n")


def _run(cfg_node, *, mode: str, prog: str, log) -> int:
    from omegaconf.errors import MissingMandatoryValue

    from .config import to_plain, to_yaml, typed_config
    from .validate import check

    try:
        typed = typed_config(cfg_node)
    except MissingMandatoryValue as e:
        key = e.full_key
        hint = " (demos=file needs demos.path=FILE, DIR or GLOB)" if key == "demos.path" else ""
        raise Refused(f"{key} is missing: set {key}=...{hint}") from None
    except ValueError as e:
        raise Refused(str(e)) from None
    try:
        cfg = check(typed)
    except ValueError as e:
        raise Refused(str(e)) from None
    names = sorted((str(n) for n in cfg.notebooks), key=list(EXPERIMENTS).index)
    runner_only = [n for n in names if n not in NOTEBOOKS]
    if mode == "notebooks" and runner_only:
        raise Refused(f"{runner_only} run with python -m rcmskill.run only (no notebook)")
    final = _results_path(cfg)
    plain = to_plain(cfg)
    from .environment import quiet_kernels
    from .provenance import code_version

    _TIMES.clear()
    started, t_start = _now(), time.perf_counter()
    _check_folder(final, cfg.paths.results)
    try:
        hold = res.Hold(final)  # one run at a time writes a folder (and cleans what a kill left)
    except res.Busy as e:
        raise Refused(
            f"{e} (paths.results={cfg.paths.results}): wait for it to end, or write elsewhere "
            "(paths.results=...)"
        ) from None
    except OSError as e:
        raise _unwritable(cfg.paths.results, e) from None
    with hold:
        try:
            work, old = _prepare(final, plain, names)  # removes its own partial copy if interrupted
        except OSError as e:  # e.g. a folder it may not write in
            raise _unwritable(cfg.paths.results, e) from None
        try:
            quiet_kernels(cfg.log_level != "warning", code_version())
            (work / res.RUN_MARKER).write_text("")
            t0 = time.perf_counter()
            if mode == "notebooks":
                errors = _execute_notebooks(cfg, names, work, final, log)
            else:
                errors = _execute_direct(cfg, names, work, log)
            wall = time.perf_counter() - t0
            failed = {n: e for n, e in errors.items() if e is not None}
            for n in names:  # a job that never reported (its worker died) did not run
                if n not in errors:
                    failed[n] = RuntimeError("it did not run")
            if failed:
                kept = res.discard(work, keep_as=final.with_name(final.name + ".failed"))
                lines = []
                for name, err in failed.items():
                    kind = getattr(err, "ename", type(err).__name__)
                    what = f"{kind}: {getattr(err, 'evalue', err)}"
                    where = (
                        kept / "notebooks" / f"{NOTEBOOKS[name]}.ipynb"
                        if mode == "notebooks"
                        else kept / "traceback" / f"{name}.txt"
                    )
                    lines.append(f"{name} failed ({what}); its traceback: {_shown(where)}")
                state = (
                    f"the results in {_shown(final)} are unchanged"
                    if final.exists()
                    else f"nothing was written to {_shown(final)}"
                )
                raise Refused("; ".join(lines) + f"; {state}")
            from .export import write_skill

            write_skill(work, cfg, work / ".cache")  # from the run's cache, before it goes
            shutil.rmtree(work / ".cache", ignore_errors=True)
            merged = list(names)
            if old is not None:
                present = set(old.get("notebooks", [])) | set(names)
                merged = [n for n in EXPERIMENTS if n in present]
            import dataclasses

            written = dataclasses.replace(cfg, notebooks=merged)
            (work / "config.yaml").write_text(to_yaml(written))
            old_prov = res.read_metrics(work, "provenance.json") if old is not None else {}
            _provenance(work, written, names, old_prov, started, dict(_TIMES), wall)
            (work / res.RUN_MARKER).unlink()
        except BaseException:
            if work.exists():
                res.discard(work)
            raise
        try:
            out = res.commit(work, final)
        except KeyboardInterrupt:
            if work.exists():  # it came before the swap began: the earlier results are unchanged
                res.discard(work)
                raise
            raise InterruptedAfterWriting(_shown(final)) from None  # held until the swap was done
    try:
        return _report(out, names, cfg, prog, log, time.perf_counter() - t_start)
    except KeyboardInterrupt:  # after the swap: the results are written
        raise InterruptedAfterWriting(_shown(final)) from None


def _report(out: Path, names, cfg, prog: str, log, took: float) -> int:
    """After the swap: where the results are, the claims missed, and the exit status."""
    from ..experiments.claims import failed as failed_claims

    log(f"results in {_shown(out)} ({took:.1f} s)")
    metrics = res.read_metrics(out)
    missed = failed_claims({n: metrics[n] for n in names if n in metrics})
    for line in missed:
        say(f"{prog}: MISSED {line}", sys.stderr)
    if missed and not cfg.allow_failed_claims:
        say(
            f"{prog}: {len(missed)} claim(s) missed; the results are written. Exit status "
            f"{EXIT_CLAIMS} (allow_failed_claims=true to exit 0)",
            sys.stderr,
        )
        return EXIT_CLAIMS
    return 0


def _is_multirun() -> bool:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    try:
        return HydraConfig.get().mode == RunMode.MULTIRUN
    except ValueError:
        return False


def main(cfg_node, *, mode: str, prog: str) -> int:
    """Run the app on a composed config; returns the exit status (multirun: records it).

    Parameters
    ----------
    cfg_node : omegaconf.DictConfig
        The composed config.
    mode : {"notebooks", "direct"}
        Run the notebooks with papermill, or the experiments in this process.
    prog : str
        The command's name, for messages.
    """

    def log(text: str) -> None:
        say(text)

    multirun = _is_multirun()
    try:
        status = _run(cfg_node, mode=mode, prog=prog, log=log)
    except Refused as e:
        if not multirun:
            raise SystemExit(f"{prog}: {e}") from None
        status, message = EXIT_ERROR, str(e)
    except InterruptedAfterWriting as e:
        say(f"{prog}: interrupted after the results were written to {e}", sys.stderr)
        raise SystemExit(EXIT_INTERRUPTED) from None
    except (KeyboardInterrupt, _interrupted()):
        stopped = (
            "queued notebooks cancelled, kernels stopped"
            if mode == "notebooks"
            else "the experiments stopped"
        )
        say(f"{prog}: interrupted; {stopped}; the earlier results are unchanged", sys.stderr)
        raise SystemExit(EXIT_INTERRUPTED) from None
    else:
        message = None
    if multirun:
        _job_report(status, message, prog)
        return 0
    return status


class InterruptedAfterWriting(Exception):
    """A Ctrl-C that came while the results were being swapped in: they are written."""


def _interrupted():
    from .kernels import Interrupted

    return Interrupted


def _job_report(status: int, message: str | None, prog: str) -> None:
    """In a multirun: mark a failed job in its folder; remember its status for the sweep."""
    from hydra.core.hydra_config import HydraConfig

    hc = HydraConfig.get()
    folder = Path(hc.runtime.output_dir)
    folder.mkdir(parents=True, exist_ok=True)
    marker = folder / "FAILED.json"
    if status == EXIT_ERROR:
        entry = {"job": hc.job.num, "overrides": list(hc.overrides.task), "error": message}
        marker.write_text(json.dumps(entry, indent=2) + "\n")
        say(
            f"{prog}: job {hc.job.num} ({' '.join(hc.overrides.task)}) failed: {message}",
            sys.stderr,
        )
    else:
        marker.unlink(missing_ok=True)
    if status == EXIT_CLAIMS:
        (folder / "CLAIMS_MISSED").write_text("see the job's results/metrics.json\n")


class SweepReport:
    """Hydra callback: after a multirun, one line per failed job and the sweep's exit status."""

    def __init__(self, **_):
        pass

    def on_multirun_start(self, config, **kwargs):
        _SWEEP["failed"].clear()
        _SWEEP["claims"].clear()

    def on_multirun_end(self, config, **kwargs):
        root = Path(config.hydra.sweep.dir)
        for marker in sorted(root.glob("*/FAILED.json")):
            _SWEEP["failed"].append(json.loads(marker.read_text()))
        _SWEEP["claims"] += sorted(str(p.parent) for p in root.glob("*/CLAIMS_MISSED"))
        if _SWEEP["failed"]:
            say(
                f"rcmskill: {len(_SWEEP['failed'])} job(s) of the sweep failed (FAILED.json in "
                f"their folders): jobs {[f['job'] for f in _SWEEP['failed']]}",
                sys.stderr,
            )

    def on_run_start(self, config, **kwargs):
        pass

    def on_run_end(self, config, **kwargs):
        pass

    def on_job_start(self, config, **kwargs):
        pass

    def on_job_end(self, config, job_return, **kwargs):
        pass


def sweep_status(allow_failed_claims: bool) -> int:
    """The exit status of the last multirun in this process (0 after a single run)."""
    if _SWEEP["failed"]:
        return EXIT_ERROR
    if _SWEEP["claims"] and not allow_failed_claims:
        return EXIT_CLAIMS
    return 0


def entry(prog: str, mode: str, argv: list[str] | None = None) -> None:
    """``python -m rcmskill.<prog>``: the Hydra app with the project's configs."""
    import hydra

    from .config import conf_dir, register

    register()
    status = {"code": 0, "allow": False}

    @hydra.main(version_base="1.3", config_path=str(conf_dir()), config_name="config")
    def _main(cfg) -> None:
        status["code"] = main(cfg, mode=mode, prog=prog)
        status["allow"] = bool(cfg.get("allow_failed_claims", False))

    if argv is not None:
        sys.argv = [sys.argv[0], *argv]
    _main()
    code = status["code"] or sweep_status(status["allow"])
    if code:
        sys.exit(code)
