"""Statistics over the jobs of a sweep, and the README's generated blocks."""

from __future__ import annotations

import json

import pytest

from rcmskill.reporting import summarize
from rcmskill.reporting.readme import blocks


def _job(root, num, seed, passage, em=50):
    folder = root / str(num) / "results"
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(f"seed: {seed}\n")
    claim = {
        "text": "passes",
        "metric": "rcm_passage_mm",
        "op": "<=",
        "threshold": 1.0,
        "value": passage,
        "passed": passage <= 1.0,
    }
    (folder / "metrics.json").write_text(
        json.dumps(
            {
                "pi2_new_rcm": {"rcm_passage_mm": passage, "em": em, "claims": {"passage": claim}},
            }
        )
    )


def test_summary_gives_median_iqr_worst_and_misses(tmp_path):
    for i, (seed, passage) in enumerate([(100, 0.1), (101, 0.3), (102, 2.0), (103, 0.2)]):
        _job(tmp_path, i, seed, passage, em=40 + i)
    rows = summarize.write(tmp_path, tmp_path / "out")
    row = next(r for r in rows if r["metric"] == "rcm_passage_mm")
    assert row["n"] == 4 and row["median"] == pytest.approx(0.25)
    assert row["worst"] == 2.0 and row["worst_seed"] == 102 and row["n_missed"] == 1
    assert row["q25"] == pytest.approx(0.175) and row["q75"] == pytest.approx(0.725)
    em = next(r for r in rows if r["metric"] == "em")
    assert "n_missed" not in em and em["max"] == 43
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "seeds 100, 101, 102, 103" in md and "| 1/4 |" in md
    assert (tmp_path / "out" / "summary.csv").read_text().startswith("notebook,metric,n,median")
    assert (tmp_path / "out" / "summary.png").stat().st_size > 5000


def test_a_claim_with_op_greater_takes_the_smallest_as_worst(tmp_path):
    for i, margin in enumerate([5.0, 1.0, 9.0]):
        folder = tmp_path / str(i) / "results"
        folder.mkdir(parents=True)
        (folder / "config.yaml").write_text(f"seed: {i}\n")
        claim = {
            "text": "margin",
            "metric": "m",
            "op": ">",
            "threshold": 2.0,
            "value": margin,
            "passed": margin > 2.0,
        }
        (folder / "metrics.json").write_text(
            json.dumps({"robot_run": {"m": margin, "claims": {"c": claim}}})
        )
    (row,) = summarize.summarize(summarize.collect(tmp_path))
    assert row["worst"] == 1.0 and row["worst_seed"] == 1 and row["n_missed"] == 1


def test_the_readme_blocks_show_seed_zero_beside_the_sweep(tmp_path):
    results = tmp_path / "results"
    _job(tmp_path / "sweep", 0, 100, 0.4)
    _job(tmp_path / "sweep", 1, 101, 1.6)
    summarize.write(tmp_path / "sweep", results / "seeds")
    claim = {
        "text": "passes",
        "metric": "rcm_passage_mm",
        "op": "<=",
        "threshold": 1.0,
        "value": 0.01,
        "passed": True,
    }
    (results / "metrics.json").write_text(
        json.dumps({"pi2_new_rcm": {"rcm_passage_mm": 0.01, "claims": {"passage": claim}}})
    )
    table = blocks(results)["claims"]
    assert "| pi2_new_rcm | passes | `rcm_passage_mm` | <= 1 | 0.01 |" in table
    assert "missed 1/2" in table and "seeds 100-101" in table
    text = "a\n<!-- claims:start -->\nold\n<!-- claims:end -->\nb\n"
    out = summarize._block(text, "claims", "new")
    assert out == "a\n<!-- claims:start -->\nnew\n<!-- claims:end -->\nb\n"
    with pytest.raises(SystemExit, match="lacks the markers"):
        summarize._block("no markers", "claims", "x")


@pytest.mark.slow
def test_the_outliers_evidence_is_what_docs_outliers_says(tmp_path):
    """``python -m rcmskill.reporting.outliers``: the marginal stiffness misses seed 101's RCM,
    the conditional one passes it; seed 107's Fig. 6 miss is a learning residual (the task's
    optimum passes, another exploration stream passes, the exploration at the passage is well
    under sigma); seed 117's DMP misses by the GMR's
    error; seed 136's path takes the wrist to its limit."""
    import json

    from rcmskill.reporting import outliers

    assert outliers.main(["--out", str(tmp_path)]) == 0
    n = json.loads((tmp_path / "outliers.json").read_text())
    eq2 = n["eq2_seed101"]
    assert eq2["marginal"]["worst_passage_mm"] > 1.0 > eq2["conditional"]["worst_passage_mm"]
    lo, _ = eq2["demos_passage_steps"]
    assert eq2["marginal"]["worst_passage_step"] < lo  # early: the timing error
    assert (
        eq2["conditional"]["stiffness_zz_at_passage"] > eq2["marginal"]["stiffness_zz_at_passage"]
    )
    fig6 = n["fig6_seed107"]
    assert fig6["final_passage_mm"]["project"] > fig6["threshold_mm"] > fig6["optimum_passage_mm"]
    assert min(fig6["final_passage_mm"].values()) < fig6["threshold_mm"]
    for u in ("0", "220"):  # the rollouts explore the passage at well under sigma
        assert 0.0 < fig6["exploration_at_passage_mm"][u] < 0.6 * fig6["noise_mm"][u]
    gmr = n["gmr_seed117"]  # the millimetre comes in at the regression, not before
    stages = list(gmr["passage_mm"].values())
    assert max(stages[:3]) < gmr["threshold_mm"] < stages[3]
    assert gmr["passage_by_components_mm"]["10"] == stages[3]
    robot = n["robot_seed136"]  # a joint at its limit before the insertion, not the learning
    assert robot["failed_sample"] == 295 and not robot["inserted"]
    assert robot["tightest_margin_deg"] < 0.1 and "out of reach" in robot["fresh_posture"]
    rules = n["eq2_by_rule"]  # chosen where both pass; the marginal one misses unseen seeds
    tuning, unseen = rules["tuning seeds 0-3"], rules["seeds 100-115"]
    assert tuning["marginal summary"]["missed"] == tuning["conditional summary"]["missed"] == 0
    assert (
        unseen["marginal summary"]["missed"] == 2 and unseen["conditional summary"]["missed"] == 0
    )
    for stem in ("eq2_seed101", "fig6_seed107", "gmr_seed117", "robot_seed136"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 10_000


def test_a_run_without_a_claims_value_is_its_worst_and_counts_as_missed():
    """A seed whose robot could not run has no ``tip_rms_mm``: it misses the claim, and the
    statistics say which seed and that it has no value (not a worst taken from the others)."""
    claim = {"metric": "tip_rms_mm", "op": "<=", "threshold": 1.0}
    runs = [
        {"seed": 1, "metrics": {"robot_run": {"tip_rms_mm": 0.02,
                                              "claims": {"t": {**claim, "passed": True}}}}},
        {"seed": 2, "metrics": {"robot_run": {"claims": {"t": {**claim, "passed": False}}}}},
    ]  # fmt: skip
    row = next(r for r in summarize.summarize(runs) if r["metric"] == "tip_rms_mm")
    assert row["n"] == 2 and row["n_missed"] == 1 and row["worst_seed"] == 2
    assert row["worst"] != row["worst"]  # NaN: no value
