"""The one row type: statistics folded from per-problem outcomes, written per layout."""

from __future__ import annotations

import math

import pytest

from graspqp.bench import (
    FAILURE_TIME,
    LAYOUTS,
    SHIFT,
    Failure,
    Outcome,
    row_from_outcomes,
    set_slowdowns,
    shifted_geometric_mean,
)


def test_the_shifted_geometric_mean_of_nothing_is_nan():
    assert math.isnan(shifted_geometric_mean([]))  # its values: tests/test_solvers.py


def outcomes() -> list[Outcome]:
    return [
        Outcome("a", 0, solve=[1e-6, 3e-6], build_solve=[2e-6, 4e-6], passed=True, tight_passed=True, residual=1e-12,
                distance=1e-9),
        Outcome("a", 1, solve=[5e-6], build_solve=[6e-6], residual=1e-3, reason="solved: infeasible"),
        Outcome("b", 0, raised=True, reason="raised RuntimeError: boom"),
        Outcome("b", 1, solve=[1e-6], build_solve=[1e-6], no_point=True, reason="failed: no point"),
    ]


def test_a_row_folds_the_outcomes():
    row = row_from_outcomes("x", outcomes(), "qp", accuracy="default", sets=["a", "b", "c"])
    assert (row.problems, row.passed, row.tight_passed, row.errors, row.no_point) == (4, 1, 1, 1, 1)
    assert row.success_rate == 0.25 and row.worst_residual == 1e-3 and row.max_distance == 1e-9
    assert row.per_set == {"a": {"problems": 2, "passed": 1}, "b": {"problems": 2, "passed": 0},
                           "c": {"problems": 0, "passed": 0}}
    assert [str(f) for f in row.failures] == ["a[1]: solved: infeasible", "b[0]: raised RuntimeError: boom",
                                              "b[1]: failed: no point"]
    assert row.failures[0] == Failure("a", 1, "solved: infeasible")
    assert row.solve_median == pytest.approx(2e-6)  # medians 2, 5, 1 µs
    assert row.penalized_sgm == pytest.approx(shifted_geometric_mean([3e-6] + [FAILURE_TIME] * 3, SHIFT))
    assert math.isnan(row.checked_sgm)


def test_slowdown_is_relative_to_the_best_row():
    good = row_from_outcomes("good", outcomes()[:1], "lp")
    bad = row_from_outcomes("bad", outcomes(), "lp")
    set_slowdowns([good, bad])
    assert good.slowdown == 1.0 and bad.slowdown > 100


def test_every_layout_writes_its_fields():
    for layout, fields in LAYOUTS.items():
        written = row_from_outcomes("x", outcomes(), layout).to_dict()
        assert list(written) == [key for key, _ in fields]
    trajectory = row_from_outcomes("x", outcomes(), "trajectory").to_dict()
    assert trajectory["worst_primal_residual"] == math.inf  # an answer without a point
    assert trajectory["failures"][0] == [1, "solved: infeasible"]


def test_shifted_geometric_mean():
    assert shifted_geometric_mean([1.0, 1.0], shift=0.0) == pytest.approx(1.0)
    assert shifted_geometric_mean([1.0, 4.0], shift=0.0) == pytest.approx(2.0)
    assert shifted_geometric_mean([0.0, 0.0], shift=1.0) == pytest.approx(0.0)
