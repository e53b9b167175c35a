"""Every check before a run: each error names the key at fault and the value it needs."""

from __future__ import annotations

import re

import numpy as np
import pytest

from rcmskill import demos
from rcmskill.pipeline.config import compose
from rcmskill.pipeline.validate import check


def test_the_paper_profile_passes_unchanged():
    cfg = compose()
    assert check(cfg) == cfg


@pytest.mark.parametrize(
    ("override", "message"),
    [
        (
            "rcm.new=[0.0,0.3,1.0]",
            r"rcm.new=\[0.0000, 0.3000, 1.0000\] is 710.3 mm above the phantom's upper wall",
        ),
        (
            "rcm.new=[-0.345,0.4342,0.10]",
            r"rcm.new=.* below the phantom's upper wall.*set its z to 0.2521",
        ),
        ("rcm.new=[-0.20,0.4342,0.2664]", r"rcm.new=.* lies outside the phantom's upper wall"),
        (
            "goal=[-0.438,0.4349,0.30]",
            r"goal=.* is not inside the phantom's cavity.*between 0.0100 and",
        ),
        ("goal=[-0.438,0.4349,0.005]", r"goal=.* is not inside the phantom's cavity"),
        (
            "start=[-0.438,0.4349,0.2429]",
            r"start=.* lies in the phantom's upper wall.*set its z above",
        ),
        ("rcm.original=[-1.2,0.4,0.2429]", r"rcm.original=.* farther than the lwr4plus's reach"),
        (
            "rcm.original=null",
            r"rcm.original=null takes it from your demonstrations \(demos=file\)",
        ),
        ("goal=null", r"goal=null takes it from your demonstrations"),
        ("pi2.new.noise=-1", r"pi2.new.noise=-1.0 is invalid: it must be finite and > 0"),
        (
            "pi2.original.n_rollouts=1",
            r"pi2.original.n_rollouts=1 is invalid: it must be an integer",
        ),
        ("pi2.original.n_reuse=10", r"pi2.original: PI2 setting n_reuse=10 is invalid"),
        ("pi2.new.snapshots=[]", r"pi2.new.snapshots=\[\] is invalid: it must be a non-empty list"),
        ("dmp.k_p=5.0", r"dmp: explicit Euler is unstable"),
        ("dmp.alpha_s=1e12", r"dmp: alpha_s=1000000000000.0 is too large .* underflows"),
        ("demos.rate=1e12", r"demos.rate=1000000000000.0 is invalid: it must be .*10000"),
        ("demos.start_radius=1e3", r"demos.start_radius=1000.0 is invalid"),
        ("demos.kind=file", r"demos.kind='file' does not choose the demos: .*=synthetic\|file"),
        ("learner.name=-1", r"learner.name='-1' does not choose the learner"),
        (
            "dmp.n_basis=2000",
            r"dmp.n_basis=2000 is invalid: it must be at most the demonstrations'",
        ),
        ("seed=-1", r"seed=-1 is invalid: it must be an integer in \[0, "),
        (
            "robot.tool_diameter=0.04",
            r"robot.tool_diameter 0.04 must be smaller than phantom.port_width",
        ),
        ("robot.frames=1", r"robot.frames=1 is invalid"),
        ("claims.passage_mm=0", r"claims.passage_mm=0.0 is invalid: it must be finite and > 0"),
        ("jobs=0", r"jobs=0 is invalid: it must be an integer in \[1, 256\]"),
        ("demos.tremor_band=[8.0,800.0]", r"demos: tremor_band"),
        ("learner=pibb", None),
        ("learner=pibb learner.h=-1", r"learner.h=-1.0 is invalid: it must be finite and > 0"),
        ("learners.target_rollouts=99999", r"target_rollouts .* <= budget"),
        ("learners.cma_es.popsize=1", r"learners.cma_es.popsize=1 is invalid"),
        ("rcm_map.grid=[0,3]", r"rcm_map.grid=\[0, 3\] is invalid"),
        ("rcm_map.extent=[-0.1,0.1]", r"rcm_map.extent=\[-0.1, 0.1\] is invalid"),
        ("pi2.new.snapshots=[1000]", r"pi2.new.snapshots=\[1000\] is invalid: none lies with"),
        ("pi2.original.snapshots=[-1000,600]", r"pi2.original.snapshots=.* none lies within"),
        ("pi2.original.n_updates=50", None),  # 100 is dropped, 0, 10, 30 and -1 kept
    ],
)
def test_a_bad_setting_is_refused_naming_the_key(override, message):
    if message is None:  # a good one, beside the bad
        check(compose(override.split()))
        return
    with pytest.raises(ValueError, match=message):
        check(compose(override.split()))


@pytest.mark.parametrize(
    "override",
    [
        "pi2.new.rcm_cost=sometimes",
        "gmm.covariance=diagonal",
        "reproduction.readings=[eq3]",
        "robot.name=ur5",
        "notebooks=[fig_everything]",
        "log_level=loud",
        "learners.names=[pi2,pi3]",
        "rcm_map.learner=newton",
        "demos.units=cm",
    ],
)
def test_an_unknown_choice_is_refused_when_composed_naming_the_key(override):
    """The choices are Enum fields: OmegaConf refuses an unknown one at composition, naming
    the key and the valid values."""
    key, value = override.split("=")
    with pytest.raises(Exception, match=key.split(".")[-1]) as err:
        compose(
            ["demos=file", "demos.path=x.csv", override] if key.startswith("demos") else [override]
        )
    text = f"{err.value} {err.value.__cause__}"  # what Hydra prints: the override and why
    assert "Invalid value" in text and value.strip("[]").split(",")[-1] in text


def _write(folder, recordings, scale=1.0):
    for i, (t, X) in enumerate(recordings):
        rows = "\n".join(
            ",".join(repr(float(v)) for v in (ti, *x)) for ti, x in zip(t, X * scale, strict=True)
        )
        (folder / f"demo{i}.csv").write_text("t,x,y,z\n" + rows + "\n")


def test_own_demonstrations_must_pass_rcm_original(tmp_path):
    cfg = compose()
    off = np.asarray(cfg.rcm.original) + [0.0367, 0.0, 0.0]
    _write(tmp_path, demos.record(cfg.demos, rcm=off, goal=cfg.goal, seed=1))
    with pytest.raises(
        ValueError,
        match=r"demonstration (\d) of 7 \([^)]*demo(\d)\.csv\) passes 3\d\.\d mm from rcm.orig",
    ) as e:
        check(compose(["demos=file", f"demos.path={tmp_path}"]))
    k, file = re.search(r"demonstration (\d) of 7 \([^)]*demo(\d)\.csv\)", str(e.value)).groups()
    assert int(file) == int(k) - 1  # the message names the file (sorted: the K-th is demoK-1)
    # told where they really pass, the run is accepted
    ok = check(
        compose(
            [
                "demos=file",
                f"demos.path={tmp_path}",
                f"rcm.original=[{off[0]},{off[1]},{off[2]}]",
                f"goal=[{off[0]},{off[1]},{off[2] - 0.08}]",
            ]
        )
    )
    np.testing.assert_allclose(ok.rcm.original, off)


def test_nulls_are_resolved_from_the_demonstrations(tmp_path):
    cfg = compose()
    recordings = demos.record(cfg.demos, rcm=cfg.rcm.original, goal=cfg.goal, seed=2)
    _write(tmp_path, recordings)
    # the estimate's depth is uncertain by ~1 cm (estimate_rcm): the default rcm.new is then
    # off the estimated wall, and the message says that the estimate is why
    nulls = ["demos=file", f"demos.path={tmp_path}", "goal=null", "rcm.original=null"]
    with pytest.raises(ValueError, match=r"rcm.new=.*below.*rcm.original=null placed the inc"):
        check(compose(nulls))
    # a wider wall tolerance keeps the default rcm.new on the wall through it
    resolved = check(
        compose(
            [
                "demos=file",
                f"demos.path={tmp_path}",
                "goal=null",
                "rcm.original=null",
                "phantom.wall_tolerance=0.02",
            ]
        )
    )
    X = demos.load(tmp_path, 1000, rate=1000.0, units="m", transform=None)
    np.testing.assert_allclose(resolved.goal, X[:, -1].mean(axis=0))
    # across the insertion line the estimate is sub-millimetre; along it, see estimate_rcm
    rcm = np.asarray(resolved.rcm.original)
    assert np.linalg.norm(rcm[:2] - np.asarray(cfg.rcm.original)[:2]) < 5e-4


def test_demonstrations_in_the_wrong_units_are_caught(tmp_path):
    cfg = compose()
    _write(tmp_path, demos.record(cfg.demos, rcm=cfg.rcm.original, goal=cfg.goal, seed=1), 1e3)
    with pytest.raises(ValueError, match=r"from the robot base.*demos.units"):
        check(compose(["demos=file", f"demos.path={tmp_path}"]))  # millimetres read as metres
    ok = check(compose(["demos=file", f"demos.path={tmp_path}", "demos.units=mm"]))
    assert ok.demos.units == "mm"


#: Values every key is tried with: negative, zero, huge, not a number, the wrong type.
PROBES = ("-1", "0", "1e12", "nan", "abc")


def _leaves(d: dict, prefix: str = ""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}"


@pytest.mark.slow  # 150 keys x 5 probes, about 10 s
@pytest.mark.parametrize("value", PROBES)
def test_every_key_refused_names_itself(value):
    """Every key of the config, with each probe: refused naming the key, or a value the run
    takes (a refusal that names another key, or none, is what a user cannot act on). The
    probes are merged into the composed paper profile as a command line's would be (Hydra's
    own composition, 0.2 s each, is tested above)."""
    from omegaconf import OmegaConf

    from rcmskill.pipeline.config import to_plain

    base = compose([])
    node = OmegaConf.structured(base)
    keys = [k for k in _leaves(to_plain(base)) if k not in ("profile",)]
    unnamed = []
    for key in keys:
        try:
            merged = OmegaConf.merge(node, OmegaConf.from_dotlist([f"{key}={value}"]))
            check(OmegaConf.to_object(merged))
        except Exception as e:  # noqa: BLE001 - any refusal must name the key
            if key.split(".")[-1] not in str(e):
                unnamed.append(f"{key}={value}: {type(e).__name__}: {str(e)[:120]}")
    assert not unnamed, "\n".join(unnamed)
