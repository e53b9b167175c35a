"""Fig. 13's map of ports: the grid on the wall, ports independent of their grid, the per-port
jobs assembled into the same map (in this process and through the runner's multirun), the
transfer thresholds, and bad settings refused by name."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rcmskill.experiments import learn, phantom_of
from rcmskill.experiments import rcm_map as experiment
from rcmskill.experiments import rcm_port as port_experiment
from rcmskill.experiments.rcm_map import PORT_KEYS, grid_ports, map_ports, port_seed, transfers
from rcmskill.pipeline import results
from rcmskill.pipeline.config import Config, compose
from rcmskill.reporting.assemble_map import assemble

# the module's fixtures are computed once, on one worker (xdist)
pytestmark = pytest.mark.xdist_group("rcm_map")

rcm_map_outcome, rcm_map, check_rcm_map = experiment.outcome, experiment.run, experiment.check
rcm_port = port_experiment.run

#: Two ports 10 cm either side of rcm.original, learned briefly, no optimum (fast).
SMALL = [
    "profile=quick",
    "rcm_map.grid=[2,1]",
    "rcm_map.extent=[0.1,0.1]",
    "rcm_map.optimum=false",
]
#: Five ports along x over +-20 cm: the outer two lie beyond the wall, the middle three on it,
#: two of them SMALL's.
WIDE = [*SMALL[:1], "rcm_map.grid=[5,1]", "rcm_map.extent=[0.2,0.0]", "rcm_map.optimum=false"]
#: Every per-port array of data/rcm_map.npz.
PER_PORT = (*PORT_KEYS, "ports", "paths", "optimum_passage_step", "on_wall", "feasible", "reason")


def same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fc":
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=True))
    return a.shape == b.shape and bool(np.array_equal(a, b))


def assert_same_data(got: dict, want: dict) -> None:
    assert sorted(got) == sorted(want)
    differ = [k for k in want if not same(got[k], want[k])]
    assert not differ, f"arrays differ: {differ}"


@pytest.fixture(scope="module")
def small():
    cfg = compose(SMALL)
    learned = learn(cfg)
    computed = map_ports(cfg, learned)
    return cfg, learned, computed, rcm_map_outcome(cfg, computed)


@pytest.fixture(scope="module")
def wide():
    cfg = compose(WIDE)
    return cfg, rcm_map(cfg)


# -- the grid -------------------------------------------------------------------------------------
def test_ports_lie_on_the_wall_and_cover_the_extent():
    cfg = Config()
    phantom = phantom_of(cfg)
    ports = grid_ports(cfg)
    assert ports.shape == (49, 3)
    w = phantom.local(ports)[:, 2]
    assert np.abs(w).max() < 1e-12  # on the wall's mid-plane
    for p in ports:
        phantom.check_port(p, "port")  # and within its footprint
    d = ports[:, :2] - np.asarray(cfg.rcm.original)[:2]
    np.testing.assert_allclose(d.min(axis=0), [-0.1, -0.1], atol=1e-12)
    np.testing.assert_allclose(d.max(axis=0), [0.1, 0.1], atol=1e-12)
    assert len(np.unique(np.round(d, 9), axis=0)) == 49
    # x varies fastest, y slowest
    assert np.all(np.diff(d[:7, 0]) > 0) and np.all(d[:7, 1] == d[0, 1])
    assert np.all(np.diff(d[::7, 1]) > 0)
    uneven = dataclasses.replace(
        cfg, rcm_map=dataclasses.replace(cfg.rcm_map, grid=[3, 1], extent=[0.05, 0.08])
    )
    d = grid_ports(uneven)[:, :2] - np.asarray(cfg.rcm.original)[:2]
    np.testing.assert_allclose(d, [[-0.05, 0], [0, 0], [0.05, 0]], atol=1e-12)


def test_a_ports_seed_comes_from_the_seed_and_the_port_alone():
    cfg = Config()
    p, q = grid_ports(cfg)[[0, 1]]
    assert port_seed(cfg, p) == port_seed(cfg, p.copy())
    assert port_seed(cfg, p) != port_seed(cfg, q)
    assert port_seed(dataclasses.replace(cfg, seed=1), p) != port_seed(cfg, p)


# -- one port, whatever its grid ------------------------------------------------------------------
def test_a_ports_results_do_not_depend_on_the_grid(small, wide):
    _, _, _, a = small
    _, b = wide
    # SMALL's two ports are WIDE's second and fourth
    np.testing.assert_array_equal(a.data["ports"], b.data["ports"][[1, 3]])
    for k in PER_PORT:
        assert same(a.data[k], b.data[k][[1, 3]]), k
    assert a.data["on_wall"].all()


def test_a_port_off_the_wall_is_reported_not_feasible(wide):
    _, out = wide
    d = out.data
    off = np.array([0, 4])
    assert not d["on_wall"][off].any() and not d["feasible"][off].any()
    assert not d["transferred"][off].any() and (d["verdict"][off] == 3).all()
    for k in PORT_KEYS:
        assert np.isnan(d[k][off]).all(), k
    assert np.isnan(d["paths"][off]).all()
    assert all("outside the phantom's upper wall" in r for r in d["reason"][off])
    assert out.metrics["n_on_wall"] == 3 and out.metrics["n_off_wall"] == 2


# -- the per-port jobs -----------------------------------------------------------------------------
def port_config(cfg, port):
    return dataclasses.replace(cfg, rcm=dataclasses.replace(cfg.rcm, new=[float(v) for v in port]))


def test_the_assembly_of_per_port_jobs_equals_the_map(small, tmp_path):
    cfg, learned, computed, want = small
    for i, port in enumerate(computed["ports"]):
        job = port_config(cfg, port)
        results.save(tmp_path / str(i) / "results", rcm_port(job), config=job)
    assembled_cfg, assembled = assemble(tmp_path)
    assert assembled_cfg.rcm_map.grid == [2, 1]
    got = rcm_map_outcome(assembled_cfg, assembled)
    assert_same_data(got.data, want.data)
    assert got.metrics == want.metrics and got.claims == want.claims


@pytest.mark.slow
def test_a_multirun_of_rcm_port_assembles_into_the_map(small, tmp_path):
    cfg, _, computed, want = small
    ports = ",".join("[" + ",".join(repr(float(v)) for v in p) + "]" for p in computed["ports"])
    env = {**os.environ, "RCMSKILL_MULTIRUN": str(tmp_path / "multirun")}

    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", *args],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )

    proc = run(
        "rcmskill.run", "rcm_port", "-m", f"rcm.new={ports}", "hydra/launcher=joblib", *SMALL
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    jobs = sorted((tmp_path / "multirun").rglob("data/rcm_port.npz"))
    assert len(jobs) == 2
    proc = run("rcmskill.assemble_map", str(tmp_path / "multirun"), "--out", str(tmp_path / "map"))
    assert proc.returncode in (0, 3), proc.stderr[-3000:]
    with np.load(tmp_path / "map" / "data" / "rcm_map.npz") as z:
        got = {k: z[k] for k in z.files}
    assert_same_data(got, want.data)
    assert (tmp_path / "map" / "figures" / "fig13_rcm_map.png").exists()
    metrics = results.read_metrics(tmp_path / "map")["rcm_map"]
    assert metrics["n_transferred"] == want.metrics["n_transferred"]


# -- transfer --------------------------------------------------------------------------------------
def test_transfer_flags_follow_the_thresholds(small):
    claims = Config().claims  # 1 mm each
    base = {
        "passage_mm": 0.5,
        "goal_mm": 0.5,
        "tip_rms_mm": 0.5,
        "shaft_rcm_mm": 0.5,
        "contacts": 0.0,
        "joint_margin_deg": 5.0,
    }
    cases = [
        ({}, True),
        ({"passage_mm": 1.0}, True),
        ({"passage_mm": 1.01}, False),
        ({"goal_mm": 2.0}, False),
        ({"tip_rms_mm": 1.5}, False),
        ({"shaft_rcm_mm": 1.2}, False),
        ({"contacts": 1.0}, False),
        ({"joint_margin_deg": -0.001}, False),
        ({"tip_rms_mm": np.nan}, False),
        ({"passage_mm": np.nan}, False),
    ]
    metrics = {k: np.array([{**base, **change}[k] for change, _ in cases]) for k in base}
    np.testing.assert_array_equal(transfers(metrics, claims), [ok for _, ok in cases])

    cfg, _, computed, out = small
    np.testing.assert_array_equal(out.data["transferred"], transfers(out.data, cfg.claims))
    # a passage threshold below every port's: none transfers, and the claim is missed
    tight = dataclasses.replace(
        cfg.claims, passage_mm=0.5 * float(np.nanmin(out.data["passage_mm"]))
    )
    strict = rcm_map_outcome(dataclasses.replace(cfg, claims=tight), computed)
    assert not strict.data["transferred"].any() and strict.metrics["n_transferred"] == 0
    assert strict.failed_claims
    # thresholds every port meets: every port the robot executed without contact transfers
    loose = dataclasses.replace(
        cfg.claims, passage_mm=1e3, goal_mm=1e3, tip_rms_mm=1e3, shaft_rcm_mm=1e3
    )
    easy = rcm_map_outcome(dataclasses.replace(cfg, claims=loose), computed)
    want = out.data["feasible"] & (out.data["contacts"] == 0)
    np.testing.assert_array_equal(easy.data["transferred"], want)


def test_the_optimum_of_a_port_bounds_its_learned_cost():
    # a 300-sample movement: its optimum takes some 5 s, the 1000-sample one's 20-35 s
    cfg = compose(
        [
            "profile=quick",
            "demos.n_samples=300",
            "rcm_map.grid=[1,1]",
            "rcm_map.budget=200",
            "rcm_map.optimum=true",
        ]
    )
    out = rcm_map(cfg)
    d = out.data
    assert d["on_wall"].all()
    assert np.isfinite(d["optimum"]).all() and (d["optimum"] > 0).all()
    np.testing.assert_allclose(d["cost_ratio"], d["cost"] / d["optimum"])
    assert (d["cost_ratio"] >= 1.0).all()  # 20 updates are far from the optimum
    assert 0 <= d["optimum_passage_step"][0] < d["paths"].shape[1]


# -- bad settings ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("rcm_map.grid=[0,3]", "rcm_map.grid"),
        ("rcm_map.grid=[3]", "rcm_map.grid"),
        ("rcm_map.extent=[-0.1,0.1]", "rcm_map.extent"),
        ("rcm_map.extent=[0.0,0.1]", "rcm_map.extent"),
        ("rcm_map.budget=5", "rcm_map.budget"),
        ("rcm_map.n_jobs=0", "rcm_map.n_jobs"),
        ("learners.pi2_cma.lam=-1", "learners.pi2_cma"),
    ],
)
def test_bad_settings_are_refused_naming_the_key(override, named):
    cfg = compose(["profile=quick", override])
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        check_rcm_map(cfg)
    with pytest.raises(ValueError, match=named.replace(".", r"\.")):
        rcm_map(cfg)  # before anything is computed


def test_the_assembly_refuses_a_folder_without_ports_or_with_two_configs(small, tmp_path):
    with pytest.raises(ValueError, match="no data/rcm_port.npz"):
        assemble(tmp_path)
    cfg, _, computed, _ = small
    for i, seed in enumerate((0, 1)):
        job = dataclasses.replace(port_config(cfg, computed["ports"][i]), seed=seed)
        out = rcm_port(job)
        results.save(tmp_path / str(i) / "results", out, config=job)
    with pytest.raises(ValueError, match="differ in seed"):
        assemble(tmp_path)


def test_a_failed_job_is_a_port_of_the_map_that_is_not_feasible(small, tmp_path):
    import json

    cfg, _, computed, want = small
    job = port_config(cfg, computed["ports"][0])
    results.save(tmp_path / "0" / "results", rcm_port(job), config=job)
    port = ",".join(repr(float(v)) for v in computed["ports"][1])
    failed = {"job": 1, "overrides": [f"rcm.new=[{port}]"], "error": "rcm.new=... is refused"}
    (tmp_path / "1").mkdir()
    (tmp_path / "1" / "FAILED.json").write_text(json.dumps(failed))
    assembled_cfg, assembled = assemble(tmp_path)
    got = rcm_map_outcome(assembled_cfg, assembled).data
    np.testing.assert_array_equal(got["ports"], want.data["ports"])
    assert same(got["passage_mm"][0], want.data["passage_mm"][0])
    assert not got["feasible"][1] and not got["transferred"][1] and np.isnan(got["passage_mm"][1])
    assert got["reason"][1] == "job failed: rcm.new=... is refused"


@pytest.mark.slow
def test_the_module_runs_as_a_command(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "rcmskill.assemble_map", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parent,
    )
    assert proc.returncode == 1 and "no data/rcm_port.npz" in proc.stderr
