"""QPProblem validation, the re-check, active rows, and soft rows (graspqp.qp)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.errors import InvalidInputError, NoSolutionFound
from graspqp.qp import QPDuals, QPProblem, Tolerance, soften
from graspqp.bench import enumerate_solution, random_problem


def small_problem() -> QPProblem:
    """min ½‖x‖² + (1, 2, 3)·x  s.t. x1 + x2 + x3 ≤ 0.5 (inactive), x₀ ≥ -0.5, |x| ≤ 1.

    Unconstrained optimum (-1, -2, -3); with the box and the lower bound on x₀ the
    optimum is (-0.5, -1, -1).
    """
    return QPProblem(
        P=np.eye(3), q=[1.0, 2.0, 3.0], G=np.array([[1.0, 1.0, 1.0], [-1.0, 0.0, 0.0]]), h=[0.5, 0.5],
        lb=-np.ones(3), ub=np.ones(3), row_labels=("sum:max", "x0:min"),
    )


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        (dict(P=np.eye(2), q=[1.0, np.nan]), "q"),
        (dict(P=[[1.0, np.inf], [np.inf, 1.0]], q=[0, 0]), "P"),
        (dict(P=np.eye(2), q=[0, 0, 0]), "q"),
        (dict(P=np.ones((2, 3)), q=[0, 0]), "P"),
        (dict(P=[[1.0, 2.0], [0.0, 1.0]], q=[0, 0]), "P"),
        (dict(P=np.eye(2), q=[0, 0], G=np.ones((1, 3)), h=[1.0]), "G"),
        (dict(P=np.eye(2), q=[0, 0], G=np.ones((2, 2)), h=[1.0]), "h"),
        (dict(P=np.eye(2), q=[0, 0], G=np.ones((1, 2))), "h"),
        (dict(P=np.eye(2), q=[0, 0], h=[1.0]), "G"),
        (dict(P=np.eye(2), q=[0, 0], G=np.ones((1, 2)), h=[-np.inf]), "h"),
        (dict(P=np.eye(2), q=[0, 0], G=np.ones((1, 2)), h=[np.nan]), "h"),
        (dict(P=np.eye(2), q=[0, 0], A=np.ones((1, 2)), b=[np.inf]), "b"),
        (dict(P=np.eye(2), q=[0, 0], A=[[1.0, np.nan]], b=[0.0]), "A"),
        (dict(P=np.eye(2), q=[0, 0], lb=[np.inf, 0.0]), "lb"),
        (dict(P=np.eye(2), q=[0, 0], ub=[0.0, -np.inf]), "ub"),
        (dict(P=np.eye(2), q=[0, 0], lb=[0.0, 1.0], ub=[1.0, 0.5]), "lb"),
        (dict(P=np.eye(2), q=[0, 0], G=np.ones((1, 2)), h=[1.0], row_labels=("a", "b")), "row_labels"),
        (dict(P=np.eye(2), q=["a", "b"]), "q"),
    ],
)
def test_bad_input_raises_invalid_input_naming_the_argument(kwargs, argument):
    with pytest.raises(InvalidInputError) as raised:
        QPProblem(**kwargs)
    assert raised.value.argument == argument
    assert argument in str(raised.value) or argument == "row_labels"


def test_infinite_bounds_that_mean_no_constraint_are_accepted():
    problem = QPProblem(np.eye(2), [0, 0], G=np.ones((2, 2)), h=[np.inf, 1.0], lb=[-np.inf, 0.0], ub=[np.inf, 2.0])
    assert problem.rhs_scale == 2.0
    assert problem.check([0.0, 0.0]).passed
    assert "not optimal" in problem.check([0.0, 0.5]).reason


def test_rounding_level_asymmetry_is_symmetrised():
    P = np.array([[2.0, 1.0], [1.0 + 1e-14, 2.0]])
    problem = QPProblem(P, [0.0, 0.0])
    assert np.array_equal(problem.P, problem.P.T)


def test_stacked_rows_are_box_then_G_then_A():
    problem = QPProblem(np.eye(2), [1, 1], G=[[1.0, 2.0]], h=[3.0], A=[[1.0, -1.0]], b=[0.5], lb=[-1, -2], ub=[1, 2])
    st = problem.stacked
    assert np.array_equal(st.C, [[1, 0], [0, 1], [1, 2], [1, -1]])
    assert np.array_equal(st.lo, [-1, -2, -np.inf, 0.5])
    assert np.array_equal(st.up, [1, 2, 3, 0.5])
    assert (st.n_box, st.n_ineq, st.n_eq) == (2, 1, 1)
    assert problem.stacked_labels == ("x[0]", "x[1]", "G[0]", "A[0]")


def test_tolerance_rejects_nonpositive_values():
    with pytest.raises(InvalidInputError):
        Tolerance(primal=0.0)
    with pytest.raises(InvalidInputError):
        Tolerance.of("tight")
    assert Tolerance.of(1e-5) == Tolerance(1e-5, 1e-5, 1e-5)


# --------------------------------------------------------------------------- the re-check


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


def test_is_convex():
    assert QPProblem(np.eye(2), [0, 0]).is_convex()
    assert not QPProblem(np.diag([1.0, -1.0]), [0, 0]).is_convex()


def test_replace_revalidates():
    problem = small_problem()
    moved = problem.replace(q=[0.0, 0.0, 0.0])
    assert moved.check([0.0, 0.0, 0.0]).passed
    with pytest.raises(InvalidInputError):
        problem.replace(q=[np.nan, 0.0, 0.0])


def test_to_qpsolvers_carries_every_group():
    problem = QPProblem(np.eye(2), [1, 1], G=[[1.0, 2.0]], h=[3.0], A=[[1.0, -1.0]], b=[0.5], lb=[-1, -2], ub=[1, 2])
    converted = problem.to_qpsolvers()
    for name in ("P", "q", "G", "h", "A", "b", "lb", "ub"):
        assert np.array_equal(getattr(converted, name), getattr(problem, name))


# --------------------------------------------------------------------------- soft rows


def conflicting_problem() -> QPProblem:
    """x₀ ≤ -1 and x₀ ≥ 1 cannot both hold; x₁ ≤ 0.2 can."""
    return QPProblem(
        np.eye(2), [0.0, -1.0], G=np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]), h=[-1.0, -1.0, 0.2],
        lb=[-5.0, -5.0], ub=[5.0, 5.0], row_labels=("limit:upper", "limit:lower", "other:x1"),
    )


def test_soften_builds_the_documented_problem():
    softened, slack = soften(conflicting_problem(), "limit", penalty=100.0, linear_penalty=2.0)
    assert softened.n == 4 and slack.rows == (0, 1) and slack.labels == ("limit:upper", "limit:lower")
    assert np.array_equal(softened.P, np.diag([1.0, 1.0, 100.0, 100.0]))
    assert np.array_equal(softened.q, [0.0, -1.0, 2.0, 2.0])
    assert np.array_equal(softened.G[:, 2:], [[-1.0, 0.0], [0.0, -1.0], [0.0, 0.0]])
    assert np.array_equal(softened.lb[2:], [0.0, 0.0]) and np.all(np.isinf(softened.ub[2:]))
    assert softened.row_labels == conflicting_problem().row_labels


def test_soften_makes_conflicting_rows_solvable_and_reports_them():
    problem = conflicting_problem()
    softened, slack = soften(problem, ["limit:upper", "limit:lower"], penalty=1e4)
    z = enumerate_solution(softened, max_sides=20)
    assert softened.check(z).passed
    x = slack.x(z)
    # Symmetric conflict: x₀ settles at 0, each soft row violated by about 1.
    assert x[0] == pytest.approx(0.0, abs=1e-9)
    assert x[1] == pytest.approx(0.2)  # the hard row still holds
    violated = slack.violations(z)
    assert [v.label for v in violated] == ["limit:upper", "limit:lower"]
    assert [v.amount for v in violated] == pytest.approx([1.0, 1.0])
    assert slack.slacks(z) == pytest.approx([1.0, 1.0])


def test_linear_penalty_makes_a_satisfiable_soft_row_exact():
    problem = QPProblem(np.eye(1), [-1.0], G=[[1.0]], h=[0.5], row_labels=("cap",))
    quadratic, slack_q = soften(problem, "cap", penalty=100.0)
    z = enumerate_solution(quadratic)
    assert slack_q.violations(z)  # quadratic only: violated by multiplier/penalty ≈ 0.005
    assert slack_q.violations(z)[0].amount == pytest.approx(0.5 / 101.0)
    exact, slack_e = soften(problem, "cap", penalty=100.0, linear_penalty=10.0)
    z = enumerate_solution(exact)
    assert slack_e.violations(z) == []
    assert slack_e.x(z) == pytest.approx([0.5])


@pytest.mark.parametrize(
    "rows, kwargs",
    [("nosuch", {}), ([7], {}), ([True], {}), ([], {}), ("limit", {"penalty": 0.0}),
     ("limit", {"penalty": np.inf}), ("limit", {"linear_penalty": -1.0})],
)
def test_soften_rejects_bad_arguments(rows, kwargs):
    with pytest.raises(InvalidInputError):
        soften(conflicting_problem(), rows, **kwargs)


def test_soften_needs_inequality_rows():
    with pytest.raises(InvalidInputError):
        soften(QPProblem(np.eye(2), [0, 0]), "all")


def test_slack_map_rejects_a_point_of_the_wrong_size():
    _, slack = soften(conflicting_problem(), "all")
    with pytest.raises(InvalidInputError):
        slack.x(np.zeros(2))
