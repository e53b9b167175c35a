"""The benchmark's rows: targets judged from the measured numbers, and a rerun of some groups
replacing only their rows."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from rcmskill.reporting import bench


def test_a_rows_target_is_judged_from_what_was_measured():
    fast = bench._row("a", "x", 0.5, max_s=1.0)
    slow = bench._row("b", "x", 1.5, max_s=1.0)
    assert (fast["target"], fast["met"], slow["met"]) == ("<= 1 s", True, False)
    ratio = bench._row("c", "x", 2.0, "peer", 1.0, max_ratio=1.3)
    assert ratio["target"] == "<= 1.3 x peer" and ratio["met"] is False
    assert bench._row("d", "x", 2.0)["target"] is None


def test_rerunning_groups_replaces_their_rows_and_keeps_the_others():
    old = [bench._row(n, "old", 1.0) for n in ("a", "b", "c")]
    new = [bench._row("b", "new", 2.0), bench._row("z", "new", 3.0)]
    merged = bench.merge_rows(old, new)
    assert [r["name"] for r in merged] == ["a", "b", "z", "c"]  # z with its group, after b
    assert [r["what"] for r in merged] == ["old", "new", "new", "old"]
    first = [bench._row("y", "new", 1.0), bench._row("c", "new", 2.0)]
    assert [r["name"] for r in bench.merge_rows(old, first)] == ["a", "b", "y", "c"]
    alone = [bench._row("w", "new", 1.0)]
    assert [r["name"] for r in bench.merge_rows(old, alone)] == ["a", "b", "c", "w"]


@pytest.mark.slow  # the command measures the gmr group
def test_the_command_with_only_keeps_the_other_groups_rows(tmp_path):
    old = [bench._row(n, "old", 1.0) for n in ("a", "b", "c")]
    path = tmp_path / "bench.json"
    path.write_text(json.dumps(old))
    subprocess.run(
        [sys.executable, "-m", "rcmskill.bench", "--only", "gmr", "--repeats", "1",
         "--json", str(path)],
        check=True, capture_output=True,
    )  # fmt: skip
    rows = json.loads(path.read_text())
    names = [r["name"] for r in rows]
    assert names[:3] == ["a", "b", "c"] and "gmr_predict" in names
    assert not list(tmp_path.glob("*.tmp"))
