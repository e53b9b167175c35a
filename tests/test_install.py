"""A non-editable install finds its configs and notebooks from any working directory."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

#: Every test here starts processes (the app, an install, a browser).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


def test_a_built_install_runs_from_anywhere(tmp_path):
    site = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--target",
            str(site),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
        cwd=tmp_path,
    )
    assert (site / "rcmskill" / "_project" / "conf" / "config.yaml").is_file()
    assert (site / "rcmskill" / "_project" / "notebooks" / "05_pi2_new_rcm.ipynb").is_file()
    env = {**os.environ, "PYTHONPATH": str(site)}
    where = subprocess.run(
        [
            sys.executable,
            "-c",
            "import rcmskill, rcmskill.pipeline.config as c; print(rcmskill.__file__); "
            "print(c.conf_dir())",
        ],
        check=True,
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    ).stdout.split()
    assert where[0].startswith(str(site)) and where[1].startswith(str(site))
    job = subprocess.run(
        [sys.executable, "-m", "rcmskill.reproduce", "--cfg", "job"],
        check=True,
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    assert "rcm:" in job.stdout and "pi2:" in job.stdout
    run = subprocess.run(
        [sys.executable, "-m", "rcmskill.run", "gmm_basis", "profile=quick", "paths.results=out"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    assert run.returncode == 0, run.stderr
    assert json.loads((tmp_path / "out" / "metrics.json").read_text())["gmm_basis"]["em_converged"]
