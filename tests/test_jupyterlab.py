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
        "JUPYTERLAB_SETTINGS_DIR": str(tmp_path / ".settings"),
    }
    # a fresh user's settings, less the first-run question about Jupyter's news
    news = tmp_path / ".settings" / "@jupyterlab" / "apputils-extension"
    news.mkdir(parents=True)
    (news / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}\n')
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


class Lab:
    """A headless Chromium on JupyterLab: open a notebook, run it all, read what it shows."""

    def __init__(self, folder: Path, url: str, token: str):
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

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
        self.folder, self.url, self.token = folder, url, token
        self.browser = webdriver.Chrome(service=Service(DRIVER), options=options)

    def open(self, notebook: str) -> None:
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support import expected_conditions as ec
        from selenium.webdriver.support.ui import WebDriverWait

        b = self.browser
        b.get(f"{self.url}/lab/tree/notebooks/{notebook}.ipynb?token={self.token}")
        wait = WebDriverWait(b, 120)
        wait.until(ec.presence_of_element_located((By.CSS_SELECTOR, ".jp-Notebook .jp-Cell")))
        # the notebook is open and its kernel started
        wait.until(
            lambda b: b.find_elements(
                By.CSS_SELECTOR, ".jp-Notebook-ExecutionIndicator[data-status='idle']"
            )
        )
        # and connected: the status bar names the kernel as idle (a user waits for this too)
        wait.until(
            lambda b: any(
                "| Idle" in e.text for e in b.find_elements(By.CSS_SELECTOR, ".jp-StatusBar-Item")
            )
        )

    def prompts(self) -> list[str]:
        from selenium.webdriver.common.by import By

        cells = self.browser.find_elements(By.CSS_SELECTOR, ".jp-CodeCell .jp-InputPrompt")
        return [p.text for p in cells]

    def errors(self) -> list:
        from selenium.webdriver.common.by import By

        error = "[data-mime-type='application/vnd.jupyter.error']"
        return self.browser.find_elements(By.CSS_SELECTOR, error)

    def finished(self) -> bool:
        seen = self.prompts()
        return bool(seen) and all(p.startswith("[") and p[1:-2].strip().isdigit() for p in seen)

    def run_all(self, timeout: float = 300) -> None:
        """Run every cell; return when all ran or one failed."""
        from selenium.common.exceptions import TimeoutException
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support import expected_conditions as ec
        from selenium.webdriver.support.ui import WebDriverWait

        b = self.browser

        def click_run_all():
            self.answer_dialogs()
            menu = b.find_elements(By.CSS_SELECTOR, ".lm-MenuBar-item")
            next(m for m in menu if m.text == "Run").click()
            WebDriverWait(b, 120).until(
                ec.element_to_be_clickable((By.CSS_SELECTOR, "li[data-command='runmenu:run-all']"))
            ).click()

        # "idle" can show before the kernel's connection is up, and a run-all then queues
        # nothing: run all again until some cell is queued or has run (no cell runs twice)
        for _ in range(6):
            click_run_all()
            try:
                WebDriverWait(b, 20).until(lambda b: any(p != "[ ]:" for p in self.prompts()))
                break
            except TimeoutException:
                continue
        # run-all stops at an error: report it below rather than time out
        WebDriverWait(b, timeout).until(lambda b: self.errors() or self.finished())

    #: Dialogs a run may meet and their answer: a run-all before the kernel's connection is up
    #: asks which kernel to start (the notebook's own is preselected).
    EXPECTED_DIALOGS = ("Select Kernel",)

    def answer_dialogs(self) -> None:
        """Accept the dialogs a user would accept as offered; fail on any other, with its text."""
        from selenium.webdriver.common.by import By

        for dialog in self.browser.find_elements(By.CSS_SELECTOR, ".jp-Dialog"):
            text = dialog.text.strip()
            if not text.startswith(self.EXPECTED_DIALOGS):
                pytest.fail(f"JupyterLab showed a dialog: {text[:500]!r}")
            dialog.find_element(By.CSS_SELECTOR, ".jp-Dialog-button.jp-mod-accept").click()
            time.sleep(0.5)

    def screenshot(self, name: str) -> None:
        """What the user saw, kept where RCMSKILL_SCREENSHOT_DIR says (the test folder else)."""
        shot = Path(os.environ.get("RCMSKILL_SCREENSHOT_DIR", self.folder)) / name
        self.browser.save_screenshot(str(shot))

    def quit(self) -> None:
        self.browser.quit()


def test_a_notebook_runs_in_jupyterlab_and_leaves_the_reproduction_untouched(lab):
    from selenium.webdriver.common.by import By

    folder, url, token = lab
    before = _digest(folder / "results")
    client = Lab(folder, url, token)
    try:
        client.open(NOTEBOOK)
        client.run_all()
        images = client.browser.find_elements(By.CSS_SELECTOR, ".jp-OutputArea-output img")
        assert not client.errors(), [e.text[:300] for e in client.errors()]
        assert client.finished() and images, "no figure in the notebook"
    finally:
        client.screenshot("jupyterlab.png")
        client.quit()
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


#: The explore view's plotly data, as the browser holds it: each trace's name and length, the
#: adapted path's points, and the numbers panel's text.
_VIEW = """
const plot = document.querySelector('.js-plotly-plot');
if (!plot || !plot.data) { return null; }
const adapted = plot.data.find(t => t.name === 'adapted');
const numbers = [...document.querySelectorAll('.widget-html-content')].map(e => e.innerText);
return {
  traces: plot.data.map(t => [t.name, t.x ? t.x.length : 0]),
  adapted: adapted ? Array.from(adapted.x).slice(0, 1000) : null,
  numbers: numbers.join(' | '),
};
"""


def test_the_explore_view_redraws_when_the_port_slider_moves(lab):
    """09_explore in JupyterLab: the 3-D view shows the adapted path; moving the port's x
    slider recomputes it: the view's data and the numbers change, and nothing shows an
    error."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    folder, url, token = lab
    client = Lab(folder, url, token)
    b = client.browser
    try:
        client.open("09_explore")
        client.run_all()
        assert not client.errors(), [e.text[:300] for e in client.errors()]
        assert client.finished()
        first = WebDriverWait(b, 120).until(
            lambda b: (v := b.execute_script(_VIEW)) and v["adapted"] and "passage" in v["numbers"]
            and "from its run in" in v["numbers"] and v
        )  # fmt: skip
        names = [name for name, _ in first["traces"]]
        assert {"phantom", "demonstrations", "before", "optimum", "adapted", "robot"} <= set(names)
        # the port's x: its slider's readout takes a typed value (let go: one change)
        readout = b.find_elements(By.CSS_SELECTOR, ".widget-slider .widget-readout")[0]
        readout.click()
        readout.send_keys(Keys.CONTROL, "a")
        readout.send_keys("0.02", Keys.ENTER)
        moved = WebDriverWait(b, 120).until(
            lambda b: (v := b.execute_script(_VIEW)) and v["adapted"] != first["adapted"]
            and v["numbers"] != first["numbers"] and "from its run in" in v["numbers"] and v
        )  # fmt: skip
        assert "Error" not in moved["numbers"], moved["numbers"]
        assert not client.errors()
        b.execute_script(  # the view as the user scrolled to it: controls, numbers, 3-D view
            "document.querySelector('.js-plotly-plot').closest('.widget-hbox')"
            ".scrollIntoView({block: 'start'});"
        )
        time.sleep(1.0)
        client.screenshot("explore.png")
    finally:
        client.quit()
