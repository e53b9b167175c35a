"""Two results folders compared array by array and metric by metric."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from rcmskill.reporting import compare


def folder(path, scale=1.0, extra=False):
    (path / "data").mkdir(parents=True)
    arrays = {"cost": scale * np.array([3.0, 2.0, np.nan]), "verdict": np.array(["a", "b"])}
    if extra:
        arrays["more"] = np.zeros(2)
    np.savez(path / "data" / "run.npz", **arrays)
    metrics = {"run": {"final": 2.0 * scale, "passed": True, "claims": {"c": {"value": 1.0}}}}
    (path / "metrics.json").write_text(json.dumps(metrics))
    return path


def test_a_copy_is_equal_and_a_change_is_named_with_its_size(tmp_path, capsys):
    a = folder(tmp_path / "a")
    shutil.copytree(a, tmp_path / "same")
    assert set(compare.compare(a, tmp_path / "same").values()) == {0.0}
    assert compare.main([str(a), str(tmp_path / "same")]) == 0
    b = folder(tmp_path / "b", scale=1 + 1e-6, extra=True)
    diffs = compare.compare(a, b)
    assert diffs["data/run.npz:cost"] == pytest.approx(1e-6, rel=1e-6)  # |3e-6| / 3
    assert diffs["metrics:run.final"] == pytest.approx(1e-6, rel=1e-6)
    assert diffs["data/run.npz:verdict"] == 0.0 and diffs["metrics:run.passed"] == 0.0
    assert diffs["data/run.npz:more"] == math.inf  # in one folder only
    capsys.readouterr()
    assert compare.main([str(a), str(b), "--rtol", "1e-9"]) == 1
    out = capsys.readouterr().out
    assert "DIFFERS" in out and "data/run.npz:cost" in out and "data/run.npz:verdict" not in out
    assert compare.main([str(a), str(b), "--rtol", "1e-3"]) == 1  # `more` still differs


def test_nans_must_sit_at_the_same_places(tmp_path):
    a, b = folder(tmp_path / "a"), folder(tmp_path / "b")
    np.savez(b / "data" / "run.npz", cost=np.array([3.0, np.nan, 2.0]), verdict=["a", "b"])
    assert compare.compare(a, b)["data/run.npz:cost"] == math.inf


def test_a_folder_that_is_not_results_is_named(tmp_path, capsys):
    a = folder(tmp_path / "a")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="empty is not a results folder"):
        compare.compare(a, tmp_path / "empty")
    assert compare.main([str(a), str(tmp_path / "empty")]) == 2
