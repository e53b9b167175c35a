"""rcmskill.results: atomic, byte-identical writes of figures, arrays, metrics, animations."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from rcmskill.experiments import Outcome
from rcmskill.pipeline import results


def _outcome(name="one", **kw) -> Outcome:
    return Outcome(name, **kw)


def _figure() -> Figure:
    fig = Figure()
    fig.subplots().plot([0, 1], [1, 0])
    return fig


def _frames():
    frames = [np.full((24, 32, 3), v, dtype=np.uint8) for v in (0, 120, 250)]
    frames[1][..., 0] = 255
    return frames


def test_save_gif_writes_a_multi_frame_gif(tmp_path):
    out = results.save_gif(_frames(), tmp_path / "run.gif", fps=10)
    with Image.open(out) as gif:
        assert gif.n_frames == 3 and gif.info["duration"] == 100
        gif.seek(1)
        assert gif.convert("RGB").getpixel((5, 5))[0] > 200


@pytest.mark.parametrize(
    ("frames", "fps", "match"),
    [([], 10, "frames is empty"), (None, 0, "fps"), ("mixed", 10, "one shape")],
)
def test_save_gif_refuses_bad_frames(tmp_path, frames, fps, match):
    if frames is None:
        frames = _frames()
    elif frames == "mixed":
        frames = [*_frames(), np.zeros((10, 10, 3), dtype=np.uint8)]
    with pytest.raises(ValueError, match=match):
        results.save_gif(frames, tmp_path / "bad.gif", fps=fps)
    assert not (tmp_path / "bad.gif").exists()


def test_save_writes_every_kind_and_merges_metrics(tmp_path):
    written = results.save(
        tmp_path,
        _outcome(
            figures={"fig01_x": _figure()},
            data={"a": np.arange(3)},
            metrics={"m": np.float64(1.5), "nan": float("nan")},
            animations={"fig01_x": (_frames(), 5.0)},
            timings={"wall_s": 0.1},
            files={"export/a.txt": "text", "export/b.bin": b"\x00\x01"},
        ),
    )
    names = sorted(p.rsplit("/", 1)[-1] for p in written["figures"])
    assert names == ["fig01_x.gif", "fig01_x.pdf", "fig01_x.png"]
    np.testing.assert_array_equal(np.load(tmp_path / "data" / "one.npz")["a"], np.arange(3))
    results.save(tmp_path, _outcome("two", metrics={"n": 2}))
    assert json.loads((tmp_path / "metrics.json").read_text()) == {
        "one": {"m": 1.5, "nan": None, "claims": {}},  # JSON has no NaN: null
        "two": {"n": 2, "claims": {}},
    }
    assert json.loads((tmp_path / "timings.json").read_text()) == {"one": {"wall_s": 0.1}}
    assert (tmp_path / "export" / "b.bin").read_bytes() == b"\x00\x01"
    with Image.open(tmp_path / "figures" / "fig01_x.gif") as gif:
        assert gif.n_frames == 3


def test_the_same_outcome_gives_the_same_bytes(tmp_path):
    """No dates in the PNG, PDF or NPZ: a rerun of the same config changes no file."""

    def write(folder):
        rng = np.random.default_rng(0)
        results.save(
            folder,
            _outcome(
                figures={"fig01_x": _figure()},
                data={"a": rng.normal(size=(50, 3))},
                metrics={"m": 1.0},
                animations={"fig01_x": (_frames(), 5.0)},
            ),
        )
        return {p.name: p.read_bytes() for p in folder.rglob("*") if p.is_file()}

    first = write(tmp_path / "a")
    import time

    time.sleep(2.1)  # numpy.savez and matplotlib's PDF would stamp another second
    assert write(tmp_path / "b") == first


def test_figures_carry_the_codes_version(tmp_path, monkeypatch):
    monkeypatch.setenv("RCMSKILL_CODE_VERSION", "rcmskill 9.9 abcdef123456")
    results.save(tmp_path, _outcome(figures={"fig01_x": _figure()}))
    with Image.open(tmp_path / "figures" / "fig01_x.png") as png:
        assert png.text["Software"] == "rcmskill 9.9 abcdef123456"
    pdf = (tmp_path / "figures" / "fig01_x.pdf").read_bytes()
    assert b"rcmskill 9.9 abcdef123456" in pdf and b"CreationDate" not in pdf


def test_the_config_is_written_beside_interactive_results_only(tmp_path):
    from rcmskill.pipeline.config import Config

    results.save(tmp_path / "mine", _outcome(), config=Config())
    assert "seed: 0" in (tmp_path / "mine" / "config.yaml").read_text()
    run = tmp_path / "run"
    run.mkdir()
    (run / results.RUN_MARKER).write_text("")
    results.save(run, _outcome(), config=Config())
    assert not (run / "config.yaml").exists()  # the app writes the run's whole config


def test_a_bad_animation_writes_nothing_and_keeps_the_earlier_files(tmp_path):
    results.save(tmp_path, _outcome(animations={"fig01_x": (_frames(), 5.0)}, metrics={"m": 1}))
    before = (tmp_path / "figures" / "fig01_x.gif").read_bytes()
    with pytest.raises(ValueError, match="animation fig01_x: fps"):
        results.save(
            tmp_path,
            _outcome(
                figures={"fig02_y": _figure()},
                data={"a": np.arange(3)},
                metrics={"m": 2},
                animations={"fig01_x": (_frames(), -1.0)},
            ),
        )
    assert (tmp_path / "figures" / "fig01_x.gif").read_bytes() == before
    assert [p.name for p in (tmp_path / "figures").iterdir()] == ["fig01_x.gif"]
    assert not (tmp_path / "data").exists()
    assert json.loads((tmp_path / "metrics.json").read_text()) == {"one": {"m": 1, "claims": {}}}


def test_written_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    results.save(tmp_path, _outcome(data={"a": np.arange(3)}, metrics={"m": 1}))
    umask = os.umask(0o022)
    os.umask(umask)
    for path in (tmp_path / "data" / "one.npz", tmp_path / "metrics.json"):
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_a_committed_stage_gets_the_usual_folder_permissions(tmp_path):
    import os
    import stat

    final = tmp_path / "results"
    work = results.stage(final)
    results.save(work, _outcome(metrics={"m": 1}))
    results.commit(work, final)
    umask = os.umask(0o022)
    os.umask(umask)
    assert stat.S_IMODE(final.stat().st_mode) == 0o777 & ~umask
    assert json.loads((final / "metrics.json").read_text()) == {"one": {"m": 1, "claims": {}}}


def test_a_ctrl_c_inside_an_uninterrupted_block_comes_after_it():
    done = []
    with pytest.raises(KeyboardInterrupt):
        with results.uninterrupted():
            os.kill(os.getpid(), signal.SIGINT)  # delivered at once to the main thread
            time.sleep(0.05)
            done.append("the block ran to its end")
    assert done == ["the block ran to its end"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored


def test_a_commit_interrupted_half_way_still_swaps_the_whole_folder(tmp_path, monkeypatch):
    final = tmp_path / "results"
    final.mkdir()
    (final / "old.txt").write_text("old")
    work = results.stage(final, copy=False)
    (work / "new.txt").write_text("new")
    rename = os.rename

    def interrupted_rename(src, dst):  # Ctrl-C between the two renames of the swap
        rename(src, dst)
        if Path(dst).name.startswith(".results.old-"):
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(results.os, "rename", interrupted_rename)
    with pytest.raises(KeyboardInterrupt):
        results.commit(work, final)
    assert (final / "new.txt").read_text() == "new" and not (final / "old.txt").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # nothing half-swapped


def test_a_stage_interrupted_while_copying_leaves_no_partial_copy(tmp_path, monkeypatch):
    final = tmp_path / "results"
    final.mkdir()
    (final / "a.txt").write_text("a")

    def interrupted_copy(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(results.shutil, "copytree", interrupted_copy)
    with pytest.raises(KeyboardInterrupt):
        results.stage(final)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_one_run_at_a_time_holds_a_results_folder(tmp_path):
    """A second writer of the same folder is refused, naming the holder; the lock goes when its
    holder lets it go (or dies: the operating system drops a flock with its process)."""
    folder = tmp_path / "out"
    with results.Hold(folder):
        with pytest.raises(results.Busy, match=rf"another run \(pid {os.getpid()}\) is writing"):
            results.Hold(folder)
        results.Hold(tmp_path / "other").release()  # another folder is not held
    with results.Hold(folder):  # free again
        pass


def test_holding_a_folder_clears_what_a_killed_run_left(tmp_path):
    """A run killed while writing leaves its working copy; killed between the two renames of
    the swap, the earlier results moved aside. The next run that holds the folder removes the
    one and puts the other back."""
    final = tmp_path / "out"
    (tmp_path / ".out.staging-dead").mkdir()
    (tmp_path / ".out.staging-dead" / "metrics.json").write_text("{}")
    aside = tmp_path / ".out.old-dead"
    aside.mkdir()
    (aside / "metrics.json").write_text('{"kept": 1}')
    (tmp_path / ".other.staging-x").mkdir()  # another folder's: not touched
    with results.Hold(final):
        pass
    assert not (tmp_path / ".out.staging-dead").exists() and not aside.exists()
    assert json.loads((final / "metrics.json").read_text()) == {"kept": 1}
    assert (tmp_path / ".other.staging-x").is_dir()
    # with the results in place, a copy moved aside is stale: removed
    aside.mkdir()
    with results.Hold(final):
        pass
    assert not aside.exists() and (final / "metrics.json").exists()
    assert not list(tmp_path.glob(".out.lock"))  # released: no file left beside the results
