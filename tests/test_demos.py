"""Tests of the synthetic demonstrator and of the demonstration loaders."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill import demos
from rcmskill.geometry import closest_approach
from rcmskill.paper import P_RCM, default_goal, default_start

CLEAN = {"tremor_amplitude": 0.0, "noise_std": 0.0}


@pytest.fixture(scope="module")
def raw():
    return demos.record()


@pytest.fixture(scope="module")
def clean():
    return demos.record(**CLEAN)


def test_same_seed_same_demos_different_seed_different():
    a, b = demos.synthesize(seed=3), demos.synthesize(seed=3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, demos.synthesize(seed=4))
    c = demos.synthesize(seed=np.random.default_rng(3))
    assert np.array_equal(a, c)


def test_seven_demos_with_their_own_start_duration_and_passage(raw, clean):
    D = demos.normalise(raw)
    assert D.shape == (7, 1000, 3)
    assert len(raw) == 7
    assert len({tuple(np.round(X[0], 4)) for _, X in raw}) == 7
    assert len({len(t) for t, _ in raw}) == 7
    passage = [t[closest_approach(X, P_RCM)[1]] / t[-1] for t, X in clean]
    assert len(set(np.round(passage, 4).tolist())) == 7
    assert np.ptp(passage) > 0.03  # the passage falls at its own fraction of each record


def test_every_demo_passes_the_rcm_and_ends_at_the_goal(raw, clean):
    D = demos.normalise(raw)
    d, _ = closest_approach(D, P_RCM)
    assert np.all(d < 5e-4)
    assert np.all(closest_approach(demos.normalise(clean), P_RCM)[0] < 1e-6)
    assert np.all([closest_approach(X, P_RCM)[0] < 1e-6 for _, X in clean])
    assert np.all(np.linalg.norm(D[:, -1] - default_goal(), axis=1) < 1e-3)


def test_starts_lie_in_the_start_ball():
    for radius in (0.05, 0.01):
        D = demos.synthesize(start_radius=radius, seed=1)
        dist = np.linalg.norm(D[:, 0] - default_start(), axis=1)
        assert np.all(dist <= radius + 3e-4)
    start = demos.synthesize(start_radius=0.0, **CLEAN)[:, 0]
    np.testing.assert_allclose(start, np.broadcast_to(default_start(), start.shape), atol=1e-12)


def test_clean_path_is_smooth_through_the_passage(clean):
    for t, X in clean:
        dt = t[1] - t[0]
        acc = np.diff(X, 2, axis=0) / dt**2
        # a velocity jump of v* ~ 0.2 m/s would show as 200 m/s^2, an acceleration jump as ~1
        assert np.abs(np.diff(acc, axis=0)).max() < 0.2
        np.testing.assert_allclose(X[-1], default_goal(), atol=1e-12)
        assert np.linalg.norm(X[1] - X[0]) / dt < 1e-4  # starts at rest (m/s)


def test_tremor_lies_in_the_physiological_band(raw, clean):
    for (t, X), (t0, X0) in zip(raw, clean, strict=True):
        assert np.array_equal(t, t0)
        residual = X - X0
        assert 5e-5 < np.abs(residual).max() < 5e-4
        n = 16 * len(t)  # zero padding for a fine frequency grid
        freq = np.fft.rfftfreq(n, d=t[1] - t[0])
        power = np.abs(np.fft.rfft(residual - residual.mean(axis=0), n=n, axis=0))
        dominant = freq[np.argmax(power, axis=0)]
        assert np.all((dominant >= 8.0) & (dominant <= 12.0)), dominant


def test_tremor_is_tapered_to_zero_at_both_ends():
    clean = demos.record(hold=(0.0, 0.0), **CLEAN)
    for (t, X), (_, X0) in zip(demos.record(noise_std=0.0, hold=(0, 0)), clean, strict=True):
        residual = np.abs(X - X0).max(axis=1)
        assert residual[0] == 0.0 and residual[-1] == 0.0
        edge = len(t) // 100  # 1% of the movement: the 5% cosine taper is below 10%
        assert residual[:edge].max() < 0.1 * 1.5e-4 and residual[-edge:].max() < 0.1 * 1.5e-4
        assert residual[len(t) // 4 : -len(t) // 4].max() > 0.3 * 1.5e-4


def test_the_recording_starts_and_ends_held_still_without_tremor(clean):
    goal = default_goal(P_RCM)
    for _, X in demos.record(noise_std=0.0, hold=(0.2, 0.3)):
        held = np.linalg.norm(X - goal, axis=1) == 0.0
        assert held[-300:].all() and held.sum() <= 301  # the hold, plus the arrival sample
        assert np.all(X[:201] == X[0]) and not np.all(X[:210] == X[0])
    shorter = demos.record(hold=(0.0, 0.0))
    assert all(len(a) == len(b) + 500 for (a, _), (b, _) in zip(clean, shorter, strict=True))


def test_starts_are_balanced_around_the_centre():
    X = demos.synthesize(**CLEAN)
    assert np.linalg.norm(X[:, 0].mean(axis=0) - default_start(P_RCM)) < 1e-9
    assert np.all(np.linalg.norm(X[:, 0] - default_start(P_RCM), axis=1) <= 0.05 + 1e-12)
    loose = demos.synthesize(balanced=False, **CLEAN)
    assert np.linalg.norm(loose[:, 0].mean(axis=0) - default_start(P_RCM)) > 1e-3


def test_record_rejects_bad_arguments():
    with pytest.raises(ValueError, match="passage_range"):
        demos.record(passage_range=(0.7, 0.5))
    with pytest.raises(ValueError, match="goal"):
        demos.record(goal=P_RCM)


def test_csv_round_trip_directory_and_glob(tmp_path, raw):
    for i, (t, X) in enumerate(raw[:3]):
        demos.save_csv(tmp_path / f"demo{i}.csv", t, X)
    (tmp_path / "notes.txt").write_text("not a demonstration")
    expected = demos.normalise(raw[:3], 200)
    np.testing.assert_array_equal(demos.load(tmp_path / "demo1.csv", 200), expected[1:2])
    np.testing.assert_array_equal(demos.load(tmp_path, 200), expected)
    np.testing.assert_array_equal(demos.load(str(tmp_path / "demo[02].csv"), 200), expected[::2])
    recs = demos.load_recordings(str(tmp_path / "*.csv"))
    assert [r[2].endswith(f"demo{i}.csv") for i, r in enumerate(recs)] == [True] * 3
    np.testing.assert_array_equal(recs[0][0], raw[0][0])


def test_csv_header_may_have_spaces(tmp_path):
    path = tmp_path / "spaced.csv"
    path.write_text(" t , x,y ,z \n0,0.1,0.2,0.3\n0.001,0.1,0.2,0.31\n\n")
    t, X, _ = demos.load_recordings(path)[0]
    np.testing.assert_array_equal(t, [0.0, 0.001])
    np.testing.assert_array_equal(X[:, 2], [0.3, 0.31])


def test_npz_round_trip_single_stacked_and_results_file(tmp_path, raw):
    t, X = raw[0]
    np.savez(tmp_path / "one.npz", t=t, X=X)
    np.testing.assert_array_equal(demos.load(tmp_path / "one.npz"), demos.normalise(raw[:1]))
    D = demos.normalise(raw)
    np.savez(
        tmp_path / "demonstrations.npz",
        demos=D,
        reproductions=D + 1.0,
        rcm=P_RCM,
        goal=default_goal(),
    )
    recs = demos.load_recordings(tmp_path / "demonstrations.npz")
    np.testing.assert_array_equal(np.stack([r[1] for r in recs]), D)
    # resampling 1 kHz samples onto 1000 samples again is the identity up to rounding
    np.testing.assert_allclose(demos.load(tmp_path / "demonstrations.npz"), D, rtol=0, atol=1e-15)
    np.testing.assert_allclose(recs[0][0][1], 1e-3)  # no t: 1 kHz
    assert recs[6][2].endswith("demos[6]")
    ts = np.stack([np.linspace(0.0, 1.0 + i, 1000) for i in range(7)])
    np.savez(tmp_path / "timed.npz", X=D, t=ts)
    assert demos.load_recordings(tmp_path / "timed.npz")[3][0][-1] == 4.0


def test_nothing_matched_names_the_path(tmp_path):
    for path in (tmp_path / "missing.csv", str(tmp_path / "*.npz"), tmp_path):
        with pytest.raises(ValueError, match="no .csv or .npz"):
            demos.load(path)
    (tmp_path / "x.txt").write_text("t,x,y,z\n")
    with pytest.raises(ValueError, match="x.txt"):
        demos.load(tmp_path / "x.txt")


GOOD = ["0.000,-0.438,0.4349,0.2429", "0.001,-0.438,0.4349,0.2428", "0.002,-0.438,0.4349,0.2427"]


def _rows(i: int, row: str) -> str:
    return "\n".join(["t,x,y,z", *GOOD[:i], row, *GOOD[i:]]) + "\n"


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        (_rows(1, "0.0005,nan,0.4349,0.2429"), 3, "finite"),
        (_rows(2, "0.0015,-0.438,inf,0.2429"), 4, "finite"),
        (_rows(1, "0.0005,-0.438,0.4349"), 3, "expected 4 cells (t,x,y,z), got 3"),
        (_rows(3, "0.003,-0.438,0.4349,0.2429,1"), 5, "got 5"),
        (_rows(2, "0.0015,-0.438,abc,0.2429"), 4, "not a number"),
        (_rows(1, "0.001,-0.438,0.4349,0.2429"), 4, "t=0.001 is not greater than the previous"),
        (_rows(3, "0.0015,-0.438,0.4349,0.2429"), 5, "t=0.0015 is not greater"),
        (_rows(2, "0.0015,5.0,0.4349,0.2429"), 4, "from the robot base"),
        ("t,x,y,w\n" + "\n".join(GOOD), 1, "header"),
        ("t,x,y\n0,1,2\n0.1,1,2\n", 1, "header"),
        ("0,1,2,3\n0.1,1,2,3\n", 1, "header"),
        ("", None, "empty"),
        ("t,x,y,z\n", None, "no data"),
        ("t,x,y,z\n" + GOOD[0] + "\n", None, "at least 2"),
    ],
)
def test_bad_csv_is_refused_with_file_and_line(tmp_path, text, line, what):
    path = tmp_path / "demo3.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        demos.load(path)
    msg = str(err.value)
    assert "demo3.csv" in msg and what in msg
    if line is not None:
        assert f"line {line}:" in msg


def test_bad_file_in_a_directory_refuses_the_whole_load(tmp_path, raw):
    demos.save_csv(tmp_path / "a.csv", *raw[0])
    (tmp_path / "b.csv").write_text(_rows(1, "0.0005,nan,0,0"))
    with pytest.raises(ValueError, match="b.csv: line 3"):
        demos.load(tmp_path)


X_OK = np.tile(P_RCM, (5, 1))
T_OK = np.arange(5) * 1e-3


def _with(a: np.ndarray, index: tuple[int, ...], value: float) -> np.ndarray:
    a = a.copy()
    a[index] = value
    return a


@pytest.mark.parametrize(
    ("arrays", "what"),
    [
        ({"X": _with(X_OK, (2, 1), np.nan)}, "sample 2: y=nan"),
        ({"X": X_OK, "t": _with(T_OK, (3,), np.inf)}, "sample 3: t=inf"),
        ({"X": X_OK, "t": _with(T_OK, (3,), 0.0)}, "sample 3: t=0.0 is not greater"),
        ({"demos": np.stack([X_OK, _with(X_OK, (4, 0), 4.0)])}, "demos[1]: sample 4"),
        ({"X": X_OK[:1]}, "at least 2"),
        ({"X": X_OK[:, :2]}, "shape (5, 2)"),
        ({"X": X_OK, "t": T_OK[:4]}, "'t' has shape (4,)"),
        ({"positions": X_OK}, "'X' or 'demos'"),
        ({"X": X_OK.astype(str)}, "dtype"),
        ({"X": X_OK.astype(object)}, "allow_pickle=False"),
    ],
)
def test_bad_npz_is_refused_naming_file_and_array(tmp_path, arrays, what):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    with pytest.raises(ValueError) as err:
        demos.load(path)
    assert "bad.npz" in str(err.value) and what in str(err.value)


@pytest.mark.parametrize("content", [b"", b"not a zip archive"])
def test_corrupt_npz_is_refused(tmp_path, content):
    path = tmp_path / "broken.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="broken.npz"):
        demos.load(path)


def test_check_recording_reports_sample_or_line():
    with pytest.raises(ValueError, match=r"^src: sample 1: t=0.0 is not greater"):
        demos.check_recording([0.0, 0.0], X_OK[:2], "src")
    with pytest.raises(ValueError, match=r"^src: line 7: x=nan"):
        demos.check_recording(T_OK[:2], _with(X_OK[:2], (1, 0), np.nan), "src", lines=[6, 7])
