"""Measuring QP backends: success counts only answers that pass the re-check, failures count at the time limit."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.bench import (
    FAILURE_TIME,
    make_bench_backend,
    measure_backend,
    qp_comparison,
    random_problem,
    reference_solution,
)
from graspqp.optim import QPProblem
from graspqp.solvers import Backend, BackendAnswer

from ..solvers.problems import WrongPointBackend as OffByAThousandthBackend
from ..solvers.problems import feasible_problem


class WrongPointBackend(Backend):
    """Says "solved" and returns a point off by 1e-3 from the unconstrained minimiser."""

    name = "wrong"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        x = np.linalg.lstsq(problem.P, -problem.q, rcond=None)[0] + 1e-3
        return BackendAnswer(x=x, status="solved", solve_time=1e-6)


class RaisingBackend(Backend):
    """Raises on every call."""

    name = "raising"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        raise RuntimeError("boom")


def with_wrong(name: str, accuracy: str) -> Backend:
    return WrongPointBackend() if name == "wrong" else make_bench_backend(name, accuracy)


def test_success_counts_only_answers_that_pass_the_recheck(recorded):
    sets = {name: s.subset(4) for name, s in recorded.items()}
    rows = {r.backend: r for r in qp_comparison(sets, ["daqp", "wrong"], ("high_accuracy",), repeats=1,
                                                factory=with_wrong)}
    assert rows["daqp"].passed == rows["daqp"].problems == 12
    assert rows["daqp"].max_distance < 1e-6
    wrong = rows["wrong"]
    assert wrong.passed == 0 and wrong.success_rate == 0.0
    assert wrong.failures and all("solved:" in f.reason for f in wrong.failures)
    # Its solve time is faster than daqp's, but failures count at the time limit.
    assert wrong.solve_sgm < rows["daqp"].solve_sgm
    assert rows["daqp"].slowdown == pytest.approx(1.0)
    assert wrong.slowdown > 10.0
    assert wrong.penalized_sgm == pytest.approx(FAILURE_TIME)


def test_a_qp_row_is_written_with_the_documented_fields(recorded):
    sets = {"towel_roll": recorded["towel_roll"].subset(2)}
    (row,) = qp_comparison(sets, ["wrong"], ("high_accuracy",), repeats=1, factory=with_wrong)
    written = row.to_dict()
    assert written["per_set"] == {"towel_roll": {"problems": 2, "passed": 0}}
    assert written["failures"][0].startswith("towel_roll[0]: solved: ")
    assert written["worst_primal_residual"] == row.worst_residual
    assert "checked_median" not in written and "layout" not in written


def test_a_backend_that_raises_is_counted_as_an_error_and_a_failure(recorded):
    problems = recorded["towel_roll"].subset(2).problems
    row = measure_backend(RaisingBackend(), problems, repeats=2)
    assert row.errors == 2 and row.passed == 0 and row.problems == 2
    assert [f.reason for f in row.failures] == ["raised RuntimeError: boom"] * 2
    assert row.to_dict()["failures"] == [[0, "raised RuntimeError: boom"], [1, "raised RuntimeError: boom"]]
    assert np.isnan(row.solve_sgm)


def test_measure_backend_writes_the_trajectory_fields(recorded):
    problems = recorded["experiment1"].subset(3).problems
    row = measure_backend("daqp", problems, repeats=2)
    written = row.to_dict()
    assert list(written) == ["backend", "problems", "passed", "errors", "success_rate", "solve_sgm", "build_solve_sgm",
                             "checked_sgm", "solve_median", "build_solve_median", "checked_median",
                             "worst_primal_residual", "max_distance", "failures"]
    assert written["passed"] == 3 and written["failures"] == []
    assert 0 < row.solve_median <= row.build_solve_median <= row.checked_median


def test_measure_backend_counts_only_answers_that_pass_the_recheck():
    problems = [feasible_problem(), random_problem(np.random.default_rng(5), 6, 12)]
    references = [reference_solution(p) for p in problems]
    good = measure_backend("daqp", problems, repeats=2, references=references)
    assert good.passed == 2 and good.success_rate == 1.0 and good.max_distance < 1e-12
    assert 0 < good.solve_median <= good.build_solve_median <= good.checked_median
    bad = measure_backend(OffByAThousandthBackend(), problems, repeats=1, references=references)
    assert bad.passed == 0 and len(bad.failures) == 2
    assert all("not optimal" in f.reason or "infeasible" in f.reason for f in bad.failures)
