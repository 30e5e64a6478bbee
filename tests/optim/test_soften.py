"""soften: penalised soft rows, and the SlackMap that reads a softened solution back."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError
from graspqp.optim import QPProblem, soften
from graspqp.bench import enumerate_solution

from .problems import conflicting_problem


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
