"""``python -m rcmskill.reproduce``: every paper figure from one command (a Hydra app).

It composes ``conf/`` (structured, so a misspelt key fails at once), checks
every setting and any demonstration files, then runs the selected notebooks
with papermill into a working copy of ``paths.results`` and swaps it in when
all of them have run. A failing notebook ends the run with a non-zero exit
and leaves the earlier results as they were; its executed copy, traceback
included, is kept in ``<paths.results>.failed/``.

Examples::

    python -m rcmskill.reproduce                              # all figures, paper profile
    python -m rcmskill.reproduce profile=quick notebooks=[pi2_new_rcm]
    python -m rcmskill.reproduce seed=3 rcm.new=[-0.36,0.43,0.25]
    python -m rcmskill.reproduce -m seed=0,1,2 hydra/launcher=joblib
"""

from __future__ import annotations

import logging
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import hydra
import papermill
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from . import pipeline
from . import results as res
from .config import NOTEBOOKS, register

__all__ = ["main", "notebook_dir", "plan", "run"]

#: Parameters a notebook may declare beyond the config's top-level keys.
EXTRA_PARAMETERS = ("results_dir",)

register()


def notebook_dir(cfg: dict) -> Path:
    """The folder of the notebooks: ``paths.notebooks``, or the project's own."""
    configured = cfg["paths"].get("notebooks")
    if configured:
        return Path(configured).resolve()
    return Path(__file__).resolve().parents[2] / "notebooks"


def plan(cfg: dict) -> list[tuple[str, Path, dict]]:
    """The notebooks to run and the parameters each gets, checked before anything runs.

    Returns
    -------
    list of (name, notebook path, parameters)
        Parameters are the config's top-level sections the notebook declares in
        its ``parameters`` cell, as plain containers (``results_dir`` is added
        by :func:`run`). A name that is not a notebook, a missing notebook, or a
        declared parameter that the config does not have is a ``ValueError``.
    """
    names = list(cfg["notebooks"])
    unknown = [n for n in names if n not in NOTEBOOKS]
    if unknown:
        raise ValueError(f"notebooks: unknown name(s) {unknown}; choose from {list(NOTEBOOKS)}")
    if len(set(names)) != len(names):
        raise ValueError(f"notebooks: {names} names a notebook twice")
    folder = notebook_dir(cfg)
    out = []
    for name in sorted(names, key=list(NOTEBOOKS).index):
        path = folder / f"{NOTEBOOKS[name]}.ipynb"
        if not path.exists():
            raise ValueError(f"notebooks: {name} has no notebook {path}")
        declared = papermill.inspect_notebook(str(path))
        stray = [k for k in declared if k not in cfg and k not in EXTRA_PARAMETERS]
        if stray:
            raise ValueError(f"{path.name} declares parameter(s) {stray} that the config lacks")
        out.append((name, path, {k: cfg[k] for k in declared if k in cfg}))
    return out


def _results_path(cfg: dict) -> Path:
    path = Path(cfg["paths"]["results"])
    if path.is_absolute():
        return path
    try:
        hc = HydraConfig.get()
        if hc.mode == RunMode.MULTIRUN:  # each job writes into its own folder
            return Path(hc.runtime.output_dir) / path
    except ValueError:  # not under Hydra
        pass
    return Path.cwd() / path


def _shown(path: Path) -> str:
    """``path`` relative to the launch directory where it lies inside it."""
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def _scrub(notebook: Path, replacements: dict[str, str]) -> None:
    """Write the executed copy with the staging folder named as the final one, and the
    project's own paths relative, so that no machine path is kept in the results."""
    if notebook.exists():
        text = notebook.read_text()
        for old, new in replacements.items():
            text = text.replace(old, new)
        notebook.write_text(text)


def _execute(jobs, work: Path, n_workers: int, log, final: Path) -> list:
    """Run the notebooks, ``n_workers`` at once; returns [(path, error)] of those that failed."""
    failures = []
    root = Path(__file__).resolve().parents[2]

    def one(i, name, path, params):
        output = work / "notebooks" / path.name
        t0 = time.perf_counter()
        try:
            papermill.execute_notebook(
                str(path),
                str(output),
                parameters={**params, "results_dir": str(work)},
                kernel_name="python3",
                cwd=str(path.parent),
                progress_bar=False,
            )
        except papermill.PapermillExecutionError as e:
            _scrub(output, {str(work): _shown(final) + ".failed", str(root) + "/": ""})
            log(
                f"[{i}/{len(jobs)}] {path.name} FAILED after {time.perf_counter() - t0:.1f} s",
                flush=True,
            )
            return path, e
        _scrub(output, {str(work): _shown(final), str(root) + "/": ""})
        log(f"[{i}/{len(jobs)}] {path.name} done in {time.perf_counter() - t0:.1f} s", flush=True)
        return None

    # kernels inherit this: one BLAS thread each, so no oversubscription with jobs > 1 and
    # the same numbers to the last bit whatever the number of jobs (a user's setting wins)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    (work / "notebooks").mkdir(parents=True, exist_ok=True)
    for i, (_, path, _) in enumerate(jobs, start=1):
        log(f"[{i}/{len(jobs)}] {path.name} queued", flush=True)
    with ThreadPoolExecutor(max_workers=n_workers) as pool:
        futures = [pool.submit(one, i, *job) for i, job in enumerate(jobs, start=1)]
        for f in futures:
            if (failed := f.result()) is not None:
                failures.append(failed)
    return failures


def run(cfg: DictConfig, log=print) -> Path:
    """Check, run the notebooks into a working copy, and swap it in.

    Returns the results folder; raises ``SystemExit`` (non-zero) on a bad
    setting or a failing notebook.
    """
    plain = OmegaConf.to_container(cfg, resolve=True)
    logging.getLogger("papermill").setLevel(logging.WARNING)
    try:
        pipeline.check_settings(plain)
        jobs = plan(plain)
    except ValueError as e:
        raise SystemExit(f"rcmskill.reproduce: {e}") from None
    final = _results_path(plain)
    if int(plain["jobs"]) < 1:
        raise SystemExit(f"rcmskill.reproduce: jobs must be >= 1, got {plain['jobs']}")
    work = res.stage(final)
    started = time.perf_counter()
    try:
        failures = _execute(jobs, work, int(plain["jobs"]), log, final)
        if failures:
            kept = res.discard(work, keep_as=final.with_name(final.name + ".failed"))
            lines = [
                f"{path.name} failed ({err.ename}: {err.evalue}); its executed copy with the "
                f"traceback: {kept / 'notebooks' / path.name}"
                for path, err in failures
            ]
            raise SystemExit(
                "rcmskill.reproduce: "
                + "; ".join(lines)
                + f"; the results in {final} are unchanged"
            )
        (work / "config.yaml").write_text(OmegaConf.to_yaml(cfg))
    except BaseException:
        if work.exists():
            res.discard(work)
        raise
    out = res.commit(work, final)
    log(f"results in {out} ({time.perf_counter() - started:.1f} s)", flush=True)
    return out


@hydra.main(version_base="1.3", config_path="../../conf", config_name="config")
def main(cfg: DictConfig) -> None:
    """Entry point of ``python -m rcmskill.reproduce``."""
    run(cfg)


if __name__ == "__main__":
    sys.exit(main())
