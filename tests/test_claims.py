"""The claims' verdicts and the lines a missed claim prints."""

from __future__ import annotations

from rcmskill.experiments.claims import failed


def _claim(value, passed=False):
    return {
        "metric": "farthest_transferred_mm",
        "value": value,
        "op": ">=",
        "threshold": 93.457,
        "passed": passed,
        "text": "the skill transfers as far as P_RCM_new",
    }


def test_a_missed_claim_is_one_line_naming_metric_value_and_threshold():
    metrics = {
        "rcm_map": {"claims": {"far": _claim(12.345678), "near": _claim(100.0, passed=True)}},
        "learners": {"claims": {"none": _claim(None)}},
        "robot_run": {},
    }
    lines = failed(metrics)
    assert lines == [
        "learners: claim 'none' failed: farthest_transferred_mm = no value, needs >= 93.457 "
        "(the skill transfers as far as P_RCM_new)",
        "rcm_map: claim 'far' failed: farthest_transferred_mm = 12.35, needs >= 93.457 "
        "(the skill transfers as far as P_RCM_new)",
    ]
