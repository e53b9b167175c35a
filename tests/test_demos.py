"""Tests of the synthetic demonstrator, of the demonstration loaders and of the RCM estimate."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill import demos
from rcmskill.core.geometry import closest_approach
from rcmskill.demos import FileDemos

FILE = FileDemos()
CLEAN = {"tremor_amplitude": 0.0, "noise_std": 0.0}


def load(path, n_samples=FILE.n_samples, **changes):
    """``demos.load`` with the file defaults of the config (``FileDemos()``) unless changed."""
    kw = {"rate": FILE.rate, "units": FILE.units, "transform": FILE.transform, **changes}
    return demos.load(path, n_samples, **kw)


def load_recordings(path, **changes):
    kw = {"rate": FILE.rate, "units": FILE.units, "transform": FILE.transform, **changes}
    return demos.load_recordings(path, **kw)


@pytest.fixture(scope="module")
def rcm(cfg):
    return np.asarray(cfg.rcm.original)


@pytest.fixture(scope="module")
def goal(cfg):
    return np.asarray(cfg.goal)


@pytest.fixture(scope="module")
def centre(cfg, rcm):
    """The centre of the demonstrations' starts."""
    return rcm + cfg.demos.start_above_rcm


@pytest.fixture(scope="module")
def record(cfg, rcm, goal):
    """``demos.record`` of the default demonstrator with some settings changed, seed 0."""

    def run(seed=0, **changes):
        return demos.record(
            dataclasses.replace(cfg.demos, **changes), rcm=rcm, goal=goal, seed=seed
        )

    return run


@pytest.fixture(scope="module")
def synthesize(cfg, rcm, goal):
    def run(seed=0, **changes):
        settings = dataclasses.replace(cfg.demos, **changes)
        return demos.synthesize(settings, rcm=rcm, goal=goal, seed=seed)

    return run


@pytest.fixture(scope="module")
def raw(record):
    return record()


@pytest.fixture(scope="module")
def clean(record):
    return record(**CLEAN)


def test_same_seed_same_demos_different_seed_different(synthesize, demonstrations):
    a, b = synthesize(seed=3), synthesize(seed=3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, synthesize(seed=4))
    assert np.array_equal(a, synthesize(seed=np.random.default_rng(3)))
    np.testing.assert_array_equal(synthesize(seed=0), demonstrations)


def test_from_settings_synthesizes_or_loads(cfg, rcm, goal, tmp_path, raw, demonstrations):
    got = demos.from_settings(cfg.demos, rcm=rcm, goal=goal, seed=0)
    np.testing.assert_array_equal(got, demonstrations)
    demos.save_csv(tmp_path / "a.csv", *raw[0])
    files = dataclasses.replace(FILE, path=str(tmp_path), n_samples=300)
    np.testing.assert_array_equal(
        demos.from_settings(files, rcm=None, goal=None, seed=None), demos.normalise(raw[:1], 300)
    )
    with pytest.raises(ValueError, match="demos.path"):
        demos.from_settings(FILE, rcm=None, goal=None, seed=None)
    with pytest.raises(ValueError, match="SyntheticDemos or FileDemos"):
        demos.from_settings({"path": "x.csv"}, rcm=None, goal=None, seed=None)


def test_seven_demos_with_their_own_start_duration_and_passage(cfg, raw, clean, rcm):
    D = demos.normalise(raw, cfg.demos.n_samples)
    assert D.shape == (7, 1000, 3)
    assert len(raw) == cfg.demos.n_demos == 7
    assert len({tuple(np.round(X[0], 4)) for _, X in raw}) == 7
    assert len({len(t) for t, _ in raw}) == 7
    assert all(t[1] - t[0] == pytest.approx(1.0 / cfg.demos.rate) for t, _ in raw)
    # each movement (the record without its holds) lasts within duration_range
    lo, hi = cfg.demos.duration_range
    hold = sum(cfg.demos.hold)
    assert all(lo - 2e-3 <= t[-1] - hold <= hi + 2e-3 for t, _ in raw)
    lead = cfg.demos.hold[0]
    passage = [(t[closest_approach(X, rcm)[1]] - lead) / (t[-1] - hold) for t, X in clean]
    assert len(set(np.round(passage, 4).tolist())) == 7
    assert np.ptp(passage) > 0.03  # the passage falls at its own fraction of each record
    assert all(
        cfg.demos.passage_range[0] - 0.01 <= p <= cfg.demos.passage_range[1] + 0.01 for p in passage
    )


def test_every_demo_passes_the_rcm_and_ends_at_the_goal(demonstrations, clean, rcm, goal):
    d, _ = closest_approach(demonstrations, rcm)
    assert np.all(d < 5e-4)
    assert np.all(closest_approach(demos.normalise(clean, 1000), rcm)[0] < 1e-6)
    assert np.all([closest_approach(X, rcm)[0] < 1e-6 for _, X in clean])
    assert np.all(np.linalg.norm(demonstrations[:, -1] - goal, axis=1) < 1e-3)


def test_starts_lie_in_the_start_ball(synthesize, centre):
    for radius in (0.05, 0.01):
        D = synthesize(start_radius=radius, seed=1)
        dist = np.linalg.norm(D[:, 0] - centre, axis=1)
        assert np.all(dist <= radius + 3e-4)
        assert dist.max() > 0.3 * radius  # and they do spread in it
    start = synthesize(start_radius=0.0, **CLEAN)[:, 0]
    np.testing.assert_allclose(start, np.broadcast_to(centre, start.shape), atol=1e-12)


def test_clean_path_is_smooth_through_the_passage(clean, goal):
    for t, X in clean:
        dt = t[1] - t[0]
        acc = np.diff(X, 2, axis=0) / dt**2
        # a velocity jump of v* ~ 0.2 m/s would show as 200 m/s^2, an acceleration jump as ~1
        assert np.abs(np.diff(acc, axis=0)).max() < 0.2
        np.testing.assert_allclose(X[-1], goal, atol=1e-12)
        assert np.linalg.norm(X[1] - X[0]) / dt < 1e-4  # starts at rest (m/s)


def test_tremor_lies_in_the_physiological_band(cfg, raw, clean):
    amplitude = cfg.demos.tremor_amplitude
    for (t, X), (t0, X0) in zip(raw, clean, strict=True):
        assert np.array_equal(t, t0)
        residual = X - X0
        assert 0.3 * amplitude < np.abs(residual).max() < 3 * amplitude
        n = 16 * len(t)  # zero padding for a fine frequency grid
        freq = np.fft.rfftfreq(n, d=t[1] - t[0])
        power = np.abs(np.fft.rfft(residual - residual.mean(axis=0), n=n, axis=0))
        dominant = freq[np.argmax(power, axis=0)]
        lo, hi = cfg.demos.tremor_band
        assert np.all((dominant >= lo) & (dominant <= hi)), dominant


def test_tremor_is_tapered_to_zero_at_both_ends(cfg, record):
    amplitude = cfg.demos.tremor_amplitude
    clean = record(hold=[0.0, 0.0], **CLEAN)
    for (t, X), (_, X0) in zip(record(noise_std=0.0, hold=[0.0, 0.0]), clean, strict=True):
        residual = np.abs(X - X0).max(axis=1)
        assert residual[0] == 0.0 and residual[-1] == 0.0
        edge = len(t) // 100  # 1% of the movement: the 5% cosine taper is below 10%
        assert residual[:edge].max() < 0.1 * amplitude and residual[-edge:].max() < 0.1 * amplitude
        assert residual[len(t) // 4 : -len(t) // 4].max() > 0.3 * amplitude


def test_the_recording_starts_and_ends_held_still_without_tremor(record, clean, goal):
    for _, X in record(noise_std=0.0, hold=[0.2, 0.3]):
        held = np.linalg.norm(X - goal, axis=1) == 0.0
        assert held[-300:].all() and held.sum() <= 301  # the hold, plus the arrival sample
        assert np.all(X[:201] == X[0]) and not np.all(X[:210] == X[0])
    shorter = record(hold=[0.0, 0.0])
    assert all(len(a) == len(b) + 500 for (a, _), (b, _) in zip(clean, shorter, strict=True))


def test_starts_are_balanced_around_the_centre(synthesize, centre):
    X = synthesize(**CLEAN)
    assert np.linalg.norm(X[:, 0].mean(axis=0) - centre) < 1e-9
    assert np.all(np.linalg.norm(X[:, 0] - centre, axis=1) <= 0.05 + 1e-12)
    loose = synthesize(balanced=False, **CLEAN)
    assert np.linalg.norm(loose[:, 0].mean(axis=0) - centre) > 1e-3


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"passage_range": [0.7, 0.5]}, "passage_range"),
        ({"duration_range": [0.0, 1.0]}, "duration_range"),
        ({"tremor_band": [8.0, 600.0]}, "tremor_band"),
        ({"n_demos": 0}, "n_demos"),
        ({"noise_std": -1e-5}, "noise_std"),
    ],
)
def test_record_rejects_bad_settings_by_name(record, changes, name):
    with pytest.raises(ValueError, match=name):
        record(**changes)


def test_record_rejects_a_goal_at_the_rcm(cfg, rcm):
    with pytest.raises(ValueError, match="goal"):
        demos.record(cfg.demos, rcm=rcm, goal=rcm, seed=0)


def test_normalise_resamples_linearly_from_first_to_last_time():
    t = np.array([0.0, 1.0, 3.0])
    X = 0.1 * np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [3.0, 2.0, 1.0]])
    D = demos.normalise([(t, X)], 4)
    np.testing.assert_allclose(D[0, :, 0], 0.1 * np.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_allclose(D[0, :, 2], 0.1 * np.array([0.0, 3.0, 2.0, 1.0]))
    with pytest.raises(ValueError, match="n_samples"):
        demos.normalise([(t, X)], 1)


def test_csv_round_trip_directory_and_glob(tmp_path, raw):
    for i, (t, X) in enumerate(raw[:3]):
        demos.save_csv(tmp_path / f"demo{i}.csv", t, X)
    (tmp_path / "notes.txt").write_text("not a demonstration")
    expected = demos.normalise(raw[:3], 200)
    np.testing.assert_array_equal(load(tmp_path / "demo1.csv", 200), expected[1:2])
    np.testing.assert_array_equal(load(tmp_path, 200), expected)
    np.testing.assert_array_equal(load(str(tmp_path / "demo[02].csv"), 200), expected[::2])
    recs = load_recordings(str(tmp_path / "*.csv"))
    assert [r[2].endswith(f"demo{i}.csv") for i, r in enumerate(recs)] == [True] * 3
    np.testing.assert_array_equal(recs[0][0], raw[0][0])
    np.testing.assert_array_equal(recs[0][1], raw[0][1])  # full float precision


def test_csv_header_may_have_spaces(tmp_path):
    path = tmp_path / "spaced.csv"
    path.write_text(" t , x,y ,z \n0,0.1,0.2,0.3\n0.001,0.1,0.2,0.31\n\n")
    t, X, _ = load_recordings(path)[0]
    np.testing.assert_array_equal(t, [0.0, 0.001])
    np.testing.assert_array_equal(X[:, 2], [0.3, 0.31])


def test_npz_round_trip_single_stacked_and_results_file(tmp_path, raw, rcm, goal):
    t, X = raw[0]
    np.savez(tmp_path / "one.npz", t=t, X=X)
    np.testing.assert_array_equal(load(tmp_path / "one.npz"), demos.normalise(raw[:1], 1000))
    D = demos.normalise(raw, 1000)
    np.savez(tmp_path / "demonstrations.npz", demos=D, reproductions=D + 1.0, rcm=rcm, goal=goal)
    recs = load_recordings(tmp_path / "demonstrations.npz")
    np.testing.assert_array_equal(np.stack([r[1] for r in recs]), D)
    # resampling 1 kHz samples onto 1000 samples again is the identity up to rounding
    np.testing.assert_allclose(load(tmp_path / "demonstrations.npz"), D, rtol=0, atol=1e-15)
    np.testing.assert_allclose(recs[0][0][1], 1.0 / FILE.rate)  # no t: sampled at demos.rate
    np.testing.assert_allclose(
        load_recordings(tmp_path / "demonstrations.npz", rate=250.0)[0][0][1], 4e-3
    )
    assert recs[6][2].endswith("demos[6]")
    ts = np.stack([np.linspace(0.0, 1.0 + i, 1000) for i in range(7)])
    np.savez(tmp_path / "timed.npz", X=D, t=ts)
    assert load_recordings(tmp_path / "timed.npz")[3][0][-1] == 4.0
    with pytest.raises(ValueError, match="demos.rate"):
        load(tmp_path / "one.npz", rate=0.0)


def test_nothing_matched_names_the_path(tmp_path):
    for path in (tmp_path / "missing.csv", str(tmp_path / "*.npz"), tmp_path):
        with pytest.raises(ValueError, match="no .csv or .npz"):
            load(path)
    (tmp_path / "x.txt").write_text("t,x,y,z\n")
    with pytest.raises(ValueError, match="x.txt"):
        load(tmp_path / "x.txt")


# -- sensor frame and units -----------------------------------------------------------------
def _write_csv(path, t, Y):
    """A CSV of sensor coordinates, unchecked (millimetres are far from the base as metres)."""
    rows = np.column_stack([t, Y]).tolist()
    path.write_text("t,x,y,z\n" + "".join(",".join(map(repr, r)) + "\n" for r in rows))


def _rotation(axis, angle):
    """Rodrigues' formula, and the quaternion [qx, qy, qz, qw] of the same rotation."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    return R, np.r_[np.sin(angle / 2) * k, np.cos(angle / 2)]


@pytest.mark.parametrize("units", ["m", "mm"])
@pytest.mark.parametrize("form", ["none", "matrix", "quaternion"])
@pytest.mark.parametrize("suffix", ["csv", "npz"])
def test_units_and_sensor_pose_recover_the_base_frame_metres(tmp_path, raw, units, form, suffix):
    t, X = raw[0]  # metres, base frame
    unit = {"m": 1.0, "mm": 1e-3}[units]
    R, q = _rotation([0.3, -1.0, 0.5], 2.1)
    p = np.array([0.2, -0.7, 0.45])  # the sensor's origin in the base frame, m
    if form == "none":
        Y, transform = X / unit, None
    else:
        Y = (X - p) @ R / unit  # sensor coordinates, in the file's unit: X = R Y + p
        if form == "matrix":
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, p / unit
            transform = T.tolist()
        else:
            transform = [*(p / unit), *q]
    if suffix == "csv":
        path = tmp_path / "sensor.csv"
        _write_csv(path, t, Y)
    else:
        path = tmp_path / "sensor.npz"
        np.savez(path, t=t, X=Y)
    got = load_recordings(path, units=units, transform=transform)[0][1]
    np.testing.assert_allclose(got, X, rtol=0, atol=1e-12)
    A, b = demos.sensor_to_base(units, transform)
    np.testing.assert_allclose(Y @ A.T + b, X, rtol=0, atol=1e-12)


def test_positions_are_checked_in_the_base_frame(tmp_path, raw):
    # millimetres read as metres put the tool hundreds of metres from the robot
    t, X = raw[0]
    np.savez(tmp_path / "mm.npz", t=t, X=1e3 * X)
    with pytest.raises(ValueError, match="from the robot base"):
        load(tmp_path / "mm.npz")
    np.testing.assert_allclose(
        load(tmp_path / "mm.npz", units="mm"), demos.normalise([raw[0]], 1000), rtol=0, atol=1e-15
    )


@pytest.mark.parametrize(
    ("units", "transform", "what"),
    [
        ("cm", None, "demos.units must be one of"),
        ("metres", None, "demos.units must be one of"),
        ("m", np.eye(3).tolist(), "demos.transform must be a 4x4"),
        ("m", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "demos.transform must be a 4x4"),
        ("m", "identity", "demos.transform must be a 4x4"),
        ("m", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0], "demos.transform: .* unit norm"),
        ("m", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, np.nan], "demos.transform must be a 4x4"),
        ("m", (2.0 * np.eye(4)).tolist(), "demos.transform: the last row"),
        ("m", np.diag([2.0, 1.0, 1.0, 1.0]).tolist(), "demos.transform: .* not a rotation"),
        ("m", np.diag([-1.0, 1.0, 1.0, 1.0]).tolist(), "demos.transform: .* not a rotation"),
        (
            "m",
            [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]],
            "demos.transform: the last",
        ),
    ],
)
def test_bad_units_or_transform_are_refused_by_name(tmp_path, raw, units, transform, what):
    with pytest.raises(ValueError, match=what):
        demos.sensor_to_base(units, transform)
    demos.save_csv(tmp_path / "a.csv", *raw[0])
    with pytest.raises(ValueError, match=what):
        load(tmp_path / "a.csv", units=units, transform=transform)


# -- file validation ------------------------------------------------------------------------
GOOD = ["0.000,-0.438,0.4349,0.2429", "0.001,-0.438,0.4349,0.2428", "0.002,-0.438,0.4349,0.2427"]


def _rows(i: int, row: str) -> str:
    return "\n".join(["t,x,y,z", *GOOD[:i], row, *GOOD[i:]]) + "\n"


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        (_rows(1, "0.0005,nan,0.4349,0.2429"), 3, "x=nan, expected a finite number"),
        (_rows(2, "0.0015,-0.438,inf,0.2429"), 4, "y=inf"),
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
        load(path)
    msg = str(err.value)
    assert "demo3.csv" in msg and what in msg
    if line is not None:
        assert f"line {line}:" in msg


def test_bad_file_in_a_directory_refuses_the_whole_load(tmp_path, raw):
    demos.save_csv(tmp_path / "a.csv", *raw[0])
    (tmp_path / "b.csv").write_text(_rows(1, "0.0005,nan,0,0"))
    with pytest.raises(ValueError, match="b.csv: line 3"):
        load(tmp_path)


X_OK = np.tile([-0.438, 0.4349, 0.2429], (5, 1))
T_OK = np.arange(5) * 1e-3


def _with(a: np.ndarray, index: tuple[int, ...], value: float) -> np.ndarray:
    a = a.copy()
    a[index] = value
    return a


@pytest.mark.parametrize(
    ("arrays", "what"),
    [
        ({"X": _with(X_OK, (2, 1), np.nan)}, "sample 2: y=nan"),
        ({"X": _with(X_OK, (1, 2), np.inf)}, "sample 1: z=inf"),
        ({"X": _with(X_OK, (2, 0), np.nan)}, "sample 2: x=nan"),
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
        load(path)
    assert "bad.npz" in str(err.value) and what in str(err.value)


@pytest.mark.parametrize("content", [b"", b"not a zip archive", b"t,x,y,z\n0,1,2,3\n"])
def test_corrupt_npz_is_refused(tmp_path, content):
    """Named, and for a file that is no zip at all, said so (numpy's own message speaks of
    pickled data)."""
    path = tmp_path / "broken.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="broken.npz") as err:
        load(path)
    assert "it is not a zip archive" in str(err.value) and "pickled" not in str(err.value)


def test_a_csv_that_is_not_utf8_is_refused_with_file_and_line(tmp_path):
    path = tmp_path / "demo3.csv"
    path.write_bytes(("t,x,y,z\n" + GOOD[0] + "\n").encode() + b"0.001,-0.43\xe9,0.4349,0.2429\n")
    with pytest.raises(ValueError, match=r"demo3.csv: line 3: not UTF-8 text \(byte 0xe9\)"):
        load(path)


def test_check_recording_reports_sample_or_line():
    with pytest.raises(ValueError, match=r"^src: sample 1: t=0.0 is not greater"):
        demos.check_recording([0.0, 0.0], X_OK[:2], "src")
    with pytest.raises(ValueError, match=r"^src: line 7: x=nan"):
        demos.check_recording(T_OK[:2], _with(X_OK[:2], (1, 0), np.nan), "src", lines=[6, 7])


# -- the incision, estimated ----------------------------------------------------------------
def test_the_rcm_estimate_lies_on_the_insertion_line_near_the_incision(demonstrations, rcm, goal):
    """``estimate_rcm`` on the default demonstrations.

    Every demonstration reaches P_RCM along the insertion axis, with the insertion speed and
    no acceleration, so the paths merge tangentially some way before the incision: from tip
    paths alone the incision's depth along the line is not identifiable (here the estimate
    sits about a centimetre above P_RCM). What is identifiable, and tested tightly: the
    estimate lies on the insertion line (through P_RCM and the goal) and every demonstration
    passes it; its place along the line is only required within 2 cm of P_RCM.
    """
    point, distances = demos.estimate_rcm(demonstrations)
    axis = (goal - rcm) / np.linalg.norm(goal - rcm)
    along = (point - rcm) @ axis
    off_line = np.linalg.norm(point - rcm - along * axis)
    assert off_line < 5e-4
    assert abs(along) < 0.02
    assert distances.shape == (7,) and np.all(distances < 5e-4)
    np.testing.assert_allclose(distances, closest_approach(demonstrations, point)[0])


def test_estimate_rcm_refuses_bad_input(demonstrations):
    with pytest.raises(ValueError, match="demos must have shape"):
        demos.estimate_rcm(demonstrations[0])
    with pytest.raises(ValueError, match="keep"):
        demos.estimate_rcm(demonstrations, keep=(0.9, 0.1))
