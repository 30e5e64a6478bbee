"""Measuring closure LP backends: success counts only answers that pass the re-check."""

from __future__ import annotations

import numpy as np

from graspqp.bench import closure_comparison, random_grasps
from graspqp.solvers import BackendAnswer, get_backend


class OverclaimingLPBackend:
    """Claims an optimum at a point with t larger than min λ (infeasible)."""

    name = "overclaiming"

    def solve(self, lp):
        m = lp.num_wrenches
        x = np.concatenate([np.full(m, 1.0 / m), [2.0 / m]])
        return BackendAnswer(x=x, status="optimal", duals=np.full(m, 1.0 / m), optimal=True)


def with_overclaiming(name: str):
    return OverclaimingLPBackend() if name == "overclaiming" else get_backend(name)


def test_lp_success_counts_only_answers_that_pass_the_recheck():
    grasps = [random_grasps(12, 2, seed=1), random_grasps(12, 3, seed=2)]
    rows, summary = closure_comparison(grasps, ["daqp", "overclaiming"], repeats=1, factory=with_overclaiming)
    daqp, wrong = rows
    assert daqp.passed == daqp.problems == sum(s["lps"] for s in summary.values()) > 0
    assert daqp.max_distance == 0.0  # daqp is its own reference here
    assert wrong.passed == 0 and wrong.worst_residual > 1e-3
    assert wrong.slowdown > daqp.slowdown


def test_an_lp_row_is_written_with_the_documented_fields():
    grasps = [random_grasps(6, 2, seed=1)]
    rows, summary = closure_comparison(grasps, ["overclaiming"], repeats=1, factory=with_overclaiming)
    written = rows[0].to_dict()
    (name,) = summary
    assert written["lps"] == summary[name]["lps"] and written["per_set"] == {name: {"lps": written["lps"], "passed": 0}}
    assert written["max_margin_distance"] != written["max_margin_distance"]  # NaN: nothing passed
    assert "worst residual" in written["failures"][0] and len(written["failures"]) <= 5
    assert "accuracy" not in written and "tight_passed" not in written
