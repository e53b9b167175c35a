"""The package's shape: imports point down the layers only, and importing changes nothing."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def lint_imports(src: Path, tmp_path: Path) -> subprocess.CompletedProcess:
    """import-linter's ``lint-imports`` on the package under ``src``, with the project's
    contract (pyproject.toml), in a fresh process."""
    config = tmp_path / "contract.toml"
    config.write_text((ROOT / "pyproject.toml").read_text())
    env = {**os.environ, "PYTHONPATH": str(src)}
    return subprocess.run(
        [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports_command;"
         "sys.argv = ['lint-imports', '--config', sys.argv[1], '--no-cache'];"
         "lint_imports_command()", str(config)],
        capture_output=True, text=True, cwd=tmp_path, env=env,
    )  # fmt: skip


@pytest.mark.slow
def test_the_layers_point_down(tmp_path):
    """commands > reporting > pipeline > experiments > figures > learning | sim | demos > core:
    the contract holds for the package as it is."""
    proc = lint_imports(ROOT / "src", tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert "1 kept, 0 broken" in proc.stdout


@pytest.mark.slow
@pytest.mark.parametrize(
    ("module", "line", "arrow"),
    [
        ("core/dmp.py", "from ..pipeline import config  # noqa", "rcmskill.core.dmp"),
        ("learning/pibb.py", "from ..experiments import claims  # noqa", "rcmskill.learning.pibb"),
        ("sim/phantom.py", "from ..learning import tasks  # noqa", "rcmskill.sim.phantom"),
        ("figures/_draw.py", "from ..experiments import claims  # noqa", "rcmskill.figures._draw"),
    ],
)
def test_the_contract_fails_on_an_import_that_points_up(tmp_path, module, line, arrow):
    """The check can fail: a science module that imports the pipeline (or the experiments, or a
    sibling science) breaks the contract, and the report names the import."""
    src = tmp_path / "src"
    shutil.copytree(ROOT / "src" / "rcmskill", src / "rcmskill")
    path = src / "rcmskill" / module
    path.write_text(path.read_text() + f"\n{line}\n")
    proc = lint_imports(src, tmp_path)
    assert proc.returncode == 1 and "BROKEN" in proc.stdout and arrow in proc.stdout, proc.stdout


@pytest.mark.slow
def test_importing_the_package_changes_nothing_in_the_process():
    """No BLAS thread limit, display formatter or umask is set by an import: the app's and the
    notebook's setup set them, explicitly (rcmskill.pipeline.environment, .notebook)."""
    code = """
import os
from threadpoolctl import threadpool_info
from IPython.core.interactiveshell import InteractiveShell
from matplotlib.figure import Figure
import numpy, scipy.linalg

def umask():
    for line in open("/proc/self/status"):
        if line.startswith("Umask:"):
            return line.split()[1]

shell = InteractiveShell.instance()
png = shell.display_formatter.formatters["image/png"]
before = ([i["num_threads"] for i in threadpool_info()], umask(), png.for_type(Figure))
import rcmskill.experiments, rcmskill.figures, rcmskill.pipeline.results, rcmskill.pipeline.app
import rcmskill.pipeline.notebook, rcmskill.sim.robot, rcmskill.reporting.summarize
after = ([i["num_threads"] for i in threadpool_info()], umask(), png.for_type(Figure))
assert before == after, (before, after)
from rcmskill.pipeline import notebook
notebook.setup("gmm_basis", ["profile=quick"])
threads = [i["num_threads"] for i in threadpool_info()]
assert set(threads) == {1} and png.for_type(Figure) is not None, threads
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
