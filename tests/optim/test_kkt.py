"""The re-check (graspqp.optim.kkt): the QP's KKT test and the force-closure LP's residuals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.closure import build_closure_lp
from graspqp.errors import NoSolutionFound
from graspqp.optim import LPProblem, QPDuals, QPProblem
from graspqp.bench import enumerate_solution, random_problem

from .problems import small_problem


def test_check_passes_the_known_optimum_and_reports_objective_and_binding_rows():
    problem = small_problem()
    x = np.array([-0.5, -1.0, -1.0])
    check = problem.check(x)
    assert check.passed, check.reason
    assert check.optimality_method == "active-set"
    assert check.objective == pytest.approx(0.5 * 2.25 + (-0.5 - 2.0 - 3.0))
    assert check.primal_residual == 0.0
    assert set(check.active) == {"x0:min", "lb[1]", "lb[2]"}
    assert set(problem.active_labels(x)) == {"x0:min", "lb[1]", "lb[2]"}
    assert list(problem.active_rows(x)) == [1]
    # The multipliers found: x0 row carries 0.5, the bounds 1 and 2 (negative: lower side).
    y = check.multipliers
    assert y.ineq == pytest.approx([0.0, 0.5])
    assert y.box == pytest.approx([0.0, -1.0, -2.0])


def test_check_rejects_an_infeasible_point_and_names_the_row():
    problem = small_problem()
    check = problem.check([-0.6, -1.0, -1.0])  # violates x0 >= -0.5
    assert not check.passed
    assert "infeasible" in check.reason and "x0:min" in check.reason
    assert check.ineq_violation == pytest.approx(0.1)
    assert check.bound_violation == 0.0


def test_check_rejects_a_feasible_point_that_is_not_optimal():
    problem = small_problem()
    check = problem.check([-0.5, -0.9, -1.0])
    assert not check.passed
    assert "not optimal" in check.reason and "infeasible" not in check.reason


def test_check_uses_correct_duals_and_survives_wrong_ones():
    problem = small_problem()
    x = np.array([-0.5, -1.0, -1.0])
    good = QPDuals.from_parts(problem, ineq=[0.0, 0.5], box=[0.0, -1.0, -2.0])
    assert problem.check(x, good).optimality_method == "duals"
    wrong = QPDuals.from_parts(problem, ineq=[3.0, -1.0], box=[1.0, 1.0, 1.0])
    check = problem.check(x, wrong)
    assert check.passed, check.reason
    assert check.optimality_method == "active-set (solver duals failed)"


@pytest.mark.parametrize("x", [None, [0.0, 0.0], [np.nan, 0.0, 0.0], [np.inf, 0.0, 0.0]])
def test_check_of_a_missing_or_broken_point_fails_without_raising(x):
    check = small_problem().check(x)
    assert not check.passed
    assert check.optimality_method == "none"


def test_equality_rows_are_checked_both_ways():
    problem = QPProblem(np.eye(2), [0.0, 0.0], A=[[1.0, 1.0]], b=[1.0])
    assert problem.check([0.5, 0.5]).passed
    high = problem.check([0.6, 0.6])
    assert not high.passed and high.eq_violation == pytest.approx(0.2)
    assert not problem.check([0.4, 0.4]).passed


def test_unconstrained_problem_check():
    problem = QPProblem(np.diag([2.0, 4.0]), [2.0, -4.0])
    assert problem.check([-1.0, 1.0]).passed
    assert not problem.check([-1.0, 1.001]).passed


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(0, 4), p=st.integers(0, 1))
def test_enumerated_optimum_passes_and_nearby_points_fail(seed, m, p):
    rng = np.random.default_rng(seed)
    problem = random_problem(rng, 3, m, p=p, box=0.02, step=0.02)
    try:
        x = enumerate_solution(problem)
    except NoSolutionFound:
        return  # an infeasible draw (equality row through the box edge): nothing to check
    assert problem.check(x).passed
    # Any other point is rejected: move along a feasible direction of the equality rows.
    direction = rng.standard_normal(3)
    if problem.A is not None:
        direction -= problem.A.T @ np.linalg.lstsq(problem.A.T, direction, rcond=None)[0]
    direction /= np.linalg.norm(direction)
    assert not problem.check(x + 1e-4 * direction).passed
    assert not problem.check(x - 1e-4 * direction).passed


# --------------------------------------------------------------------------- the LP


def test_lp_check_passes_the_exact_optimum_and_rejects_a_wrong_one():
    """W = [I, −I]: λ uniform, t* = 1/12, and the dual s = 1/12 certify it."""
    lp = build_closure_lp(np.hstack([np.eye(6), -np.eye(6)]))
    exact = np.full(13, 1.0 / 12)
    check = lp.check(exact, np.full(12, 1.0 / 12))
    assert check.passed and check.reason == ""
    assert check.margin == pytest.approx(1.0 / 12)
    assert check.residuals.worst <= 1e-12
    overclaimed = exact.copy()
    overclaimed[-1] = 2.0 / 12  # t above min λ: infeasible
    rejected = lp.check(overclaimed, np.full(12, 1.0 / 12))
    assert not rejected.passed and rejected.residuals.bound == pytest.approx(1.0 / 12)
    assert "re-check: equality" in rejected.reason
    missing = lp.check(None)
    assert not missing.passed and np.isnan(missing.margin)


def test_lp_checks_of_a_batch_equal_the_single_checks():
    rng = np.random.default_rng(5)
    lps = [build_closure_lp(rng.normal(size=(6, 12))) for _ in range(3)]
    points = [np.append(np.full(12, 1.0 / 12), 0.0), None, np.zeros(5)]
    duals = [np.full(12, 1.0 / 12), None, None]
    batch = LPProblem.check_many(lps, points, duals)
    for lp, x, y, check in zip(lps, points, duals, batch):
        single = lp.check(x, y)
        assert single.passed == check.passed
        np.testing.assert_array_equal(single.row, check.row)
