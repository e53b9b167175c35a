"""A real client: JupyterLab on 127.0.0.1, driven by headless Chromium, runs a notebook.

Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them); without them
the test is skipped, unless ``RCMSKILL_BROWSER_TEST=required`` (as in CI) makes that a failure.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

#: Every test here starts processes (the app, an install, a browser).
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = "03_gmr_regression"
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")

if not (CHROMIUM and DRIVER):
    if os.environ.get("RCMSKILL_BROWSER_TEST") == "required":
        raise RuntimeError("the browser test is required but chromium/chromedriver are missing")
    pytest.skip("chromium and chromium-driver are not installed", allow_module_level=True)


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture()
def lab(tmp_path):
    """JupyterLab serving a copy of the project's notebooks beside a results folder."""
    shutil.copytree(ROOT / "notebooks", tmp_path / "notebooks")
    (tmp_path / "results" / "figures").mkdir(parents=True)
    (tmp_path / "results" / "figures" / "fig05_gmr_regression.png").write_bytes(
        b"the reproduction's"
    )
    (tmp_path / "results" / "metrics.json").write_text("{}\n")
    port, token = _port(), "rcmskill-test"
    env = {
        **os.environ,
        "JUPYTER_CONFIG_DIR": str(tmp_path / ".jupyter"),
        "JUPYTER_RUNTIME_DIR": str(tmp_path / ".runtime"),
        "JUPYTER_DATA_DIR": str(tmp_path / ".data"),
    }
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.pop(var, None)  # JupyterLab as a user starts it: BLAS free to use both cores
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "jupyterlab",
            "--no-browser",
            "--ip=127.0.0.1",
            f"--port={port}",
            f"--IdentityProvider.token={token}",
            f"--ServerApp.root_dir={tmp_path}",
            "--ServerApp.open_browser=False",
            "--ServerApp.allow_root=True",
        ],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}"
    for _ in range(120):
        try:
            urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2)
            break
        except OSError:
            time.sleep(0.5)
    else:
        server.kill()
        pytest.fail("JupyterLab did not start")
    yield tmp_path, url, token
    server.terminate()
    try:
        server.wait(timeout=20)
    except subprocess.TimeoutExpired:
        server.kill()


def test_a_notebook_runs_in_jupyterlab_and_leaves_the_reproduction_untouched(lab):
    from selenium import webdriver
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as ec
    from selenium.webdriver.support.ui import WebDriverWait

    folder, url, token = lab
    before = _digest(folder / "results")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1400,1000",
        f"--user-data-dir={folder / '.chrome'}",
    ):
        options.add_argument(flag)
    browser = webdriver.Chrome(service=Service(DRIVER), options=options)
    try:
        browser.get(f"{url}/lab/tree/notebooks/{NOTEBOOK}.ipynb?token={token}")
        wait = WebDriverWait(browser, 120)
        wait.until(ec.presence_of_element_located((By.CSS_SELECTOR, ".jp-Notebook .jp-Cell")))
        # the notebook is open and its kernel started
        wait.until(
            lambda b: b.find_elements(
                By.CSS_SELECTOR, ".jp-Notebook-ExecutionIndicator[data-status='idle']"
            )
        )

        def prompts(b):
            cells = b.find_elements(By.CSS_SELECTOR, ".jp-CodeCell .jp-InputPrompt")
            return [p.text for p in cells]

        def run_all():
            menu = browser.find_elements(By.CSS_SELECTOR, ".lm-MenuBar-item")
            next(m for m in menu if m.text == "Run").click()
            wait.until(
                ec.element_to_be_clickable((By.CSS_SELECTOR, "li[data-command='runmenu:run-all']"))
            ).click()

        # "idle" can show before the kernel's connection is up, and a run-all then queues
        # nothing: run all again until some cell is queued or has run (no cell runs twice)
        for _ in range(6):
            run_all()
            try:
                WebDriverWait(browser, 20).until(lambda b: any(p != "[ ]:" for p in prompts(b)))
                break
            except TimeoutException:
                continue

        def finished(b):
            seen = prompts(b)
            return seen and all(p.startswith("[") and p[1:-2].strip().isdigit() for p in seen)

        def errors(b):
            error = "[data-mime-type='application/vnd.jupyter.error']"
            return b.find_elements(By.CSS_SELECTOR, error)

        # run-all stops at an error: report it below rather than time out
        WebDriverWait(browser, 300).until(lambda b: errors(b) or finished(b))
        images = browser.find_elements(By.CSS_SELECTOR, ".jp-OutputArea-output img")
        assert not errors(browser), [e.text[:300] for e in errors(browser)]
        assert finished(browser) and images, "no figure in the notebook"
    finally:
        # what the user saw, kept where RCMSKILL_SCREENSHOT_DIR says (the test folder otherwise)
        shot = Path(os.environ.get("RCMSKILL_SCREENSHOT_DIR", folder)) / "jupyterlab.png"
        browser.save_screenshot(str(shot))
        browser.quit()
    out = folder / "results" / "interactive" / NOTEBOOK
    assert (out / "figures" / "fig05_gmr_regression.png").stat().st_size > 5000
    assert (out / "config.yaml").exists()
    metrics = json.loads((out / "metrics.json").read_text())
    assert all(c["passed"] for c in metrics["gmr_regression"]["claims"].values())
    after = {
        k: v for k, v in _digest(folder / "results").items() if not k.startswith("interactive/")
    }
    assert after == before  # the reproduction's results are untouched
    # and the numbers are the app's: the same arrays from the kernel-free runner
    subprocess.run(
        [sys.executable, "-m", "rcmskill.run", "gmr_regression", f"paths.results={folder / 'app'}"],
        check=True,
        capture_output=True,
        cwd=folder,
    )
    a = np.load(out / "data" / "gmr_regression.npz")
    b = np.load(folder / "app" / "data" / "gmr_regression.npz")
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
