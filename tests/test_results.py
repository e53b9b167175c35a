"""Tests of rcmskill.results: atomic writes of figures, arrays, metrics and animations."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from rcmskill import results  # noqa: E402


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
    fig = plt.figure()
    written = results.save(
        tmp_path,
        "one",
        figures={"fig01_x": fig},
        data={"a": np.arange(3)},
        metrics={"m": np.float64(1.5)},
        animations={"fig01_x": (_frames(), 5.0)},
    )
    plt.close(fig)
    names = sorted(p.rsplit("/", 1)[-1] for p in written["figures"])
    assert names == ["fig01_x.gif", "fig01_x.pdf", "fig01_x.png"]
    np.testing.assert_array_equal(np.load(tmp_path / "data" / "one.npz")["a"], np.arange(3))
    results.save(tmp_path, "two", metrics={"n": 2})
    assert json.loads((tmp_path / "metrics.json").read_text()) == {
        "one": {"m": 1.5},
        "two": {"n": 2},
    }
    with Image.open(tmp_path / "figures" / "fig01_x.gif") as gif:
        assert gif.n_frames == 3


def test_a_bad_animation_writes_nothing_and_keeps_the_earlier_files(tmp_path):
    results.save(tmp_path, "one", animations={"fig01_x": (_frames(), 5.0)}, metrics={"m": 1})
    before = (tmp_path / "figures" / "fig01_x.gif").read_bytes()
    fig = plt.figure()
    with pytest.raises(ValueError, match="animation fig01_x: fps"):
        results.save(
            tmp_path,
            "one",
            figures={"fig02_y": fig},
            data={"a": np.arange(3)},
            metrics={"m": 2},
            animations={"fig01_x": (_frames(), -1.0)},
        )
    plt.close(fig)
    assert (tmp_path / "figures" / "fig01_x.gif").read_bytes() == before
    assert [p.name for p in (tmp_path / "figures").iterdir()] == ["fig01_x.gif"]
    assert not (tmp_path / "data").exists()
    assert json.loads((tmp_path / "metrics.json").read_text()) == {"one": {"m": 1}}


def test_written_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    results.save(tmp_path, "one", data={"a": np.arange(3)}, metrics={"m": 1})
    umask = os.umask(0o022)
    os.umask(umask)
    for path in (tmp_path / "data" / "one.npz", tmp_path / "metrics.json"):
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_a_committed_stage_gets_the_usual_folder_permissions(tmp_path):
    import os
    import stat

    final = tmp_path / "results"
    work = results.stage(final)
    results.save(work, "one", metrics={"m": 1})
    results.commit(work, final)
    umask = os.umask(0o022)
    os.umask(umask)
    assert stat.S_IMODE(final.stat().st_mode) == 0o777 & ~umask
    assert json.loads((final / "metrics.json").read_text()) == {"one": {"m": 1}}
