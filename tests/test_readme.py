"""The README's promises: its Python section runs as written; what it cites is in the repository."""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_the_python_section_runs_exactly_as_written():
    """From demonstration arrays to a skill, the skill adapted through the new port by PI2, the
    task's optimum and a robot run: no config object, at most 20 lines."""
    section = README.split("## Use it from Python", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 20
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})  # noqa: S102 - the README's own snippet
    ratio, robot = out.getvalue().splitlines()
    tip, shaft = (float(v) for v in robot.split())
    assert ratio.startswith("PI2 at ") and float(ratio.split()[2]) >= 1.0
    assert tip < 1.0 and shaft < 1.0  # mm: the robot follows it through the port


def test_the_readme_is_the_front_page():
    """At most 15 kB: what the project is, the quick start, exit codes, figures, claims,
    layout and development; the rest lives in docs/."""
    assert len(README.encode()) <= 15_000
    for heading in ("## Quick start", "## Use it from Python", "## The figures", "## Layout"):
        assert heading in README


#: Folders of the machines the project was made on (spelt so that this file does not hold them).
MACHINE_PATHS = tuple("/" + name + "/" for name in ("work", "root", "home/runner"))


def test_nothing_cites_a_file_outside_the_repository():
    """Every ``*.md`` named in a tracked file is tracked (a reader of a clone has nothing
    else), and no file names a path of the machine it was made on."""
    tracked = subprocess.run(
        ["git", "ls-files"], capture_output=True, text=True, cwd=ROOT, check=True
    ).stdout.split()
    names = {Path(f).name.lower() for f in tracked}
    missing = []
    for f in tracked:
        if f.endswith((".py", ".md", ".ipynb", ".yaml", ".toml")):
            text = (ROOT / f).read_text(errors="ignore")
            missing += [f"{f}: {c}" for c in re.findall(r"\b([\w-]+\.md)\b", text)
                        if c.lower() not in names]  # fmt: skip
            assert not any(m in text for m in MACHINE_PATHS), f
    assert not missing, missing
