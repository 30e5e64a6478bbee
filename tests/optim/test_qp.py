"""QPProblem: validation naming the argument, infinite bounds, the stacked form, conversions."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError
from graspqp.optim import QPProblem

from .problems import small_problem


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


def test_the_old_graspqp_qp_path_still_works_and_says_where_to_go():
    import importlib
    import sys

    import graspqp.optim as optim

    sys.modules.pop("graspqp.qp", None)
    with pytest.warns(DeprecationWarning, match="graspqp.optim"):
        old = importlib.import_module("graspqp.qp")
    assert old.QPProblem is QPProblem and old.soften is optim.soften and old.Tolerance is optim.Tolerance
