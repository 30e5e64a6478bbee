"""The solver chain: every answer re-checked, rejected answers and exceptions become attempts, fallback."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import NoSolutionFound
from graspqp.solvers import FALLBACK_ORDER, QPSolver, available_solvers, make_solver
from graspqp.bench import reference_solution

from .problems import NoPointBackend, RaisingBackend, WrongPointBackend, feasible_problem, infeasible_problem

BACKENDS = available_solvers()


def test_a_wrong_point_is_rejected_by_the_recheck_and_the_fallback_is_used():
    problem = feasible_problem()
    wrong = WrongPointBackend()
    solution = QPSolver([wrong, "daqp"]).solve(problem)
    assert wrong.calls == 1
    assert solution.backend == "daqp" and solution.fell_back
    first, second = solution.attempts
    assert first.backend == "fake:wrong" and not first.accepted and first.status == "solved"
    assert "infeasible" in first.reason or "not optimal" in first.reason
    assert second.accepted
    assert np.max(np.abs(solution.x - reference_solution(problem))) < 1e-12


def test_an_exception_or_a_missing_point_becomes_a_rejected_attempt():
    problem = feasible_problem()
    solution = QPSolver([RaisingBackend(), NoPointBackend(), "daqp"]).solve(problem)
    raised, empty, good = solution.attempts
    assert raised.status == "error" and raised.error == "ValueError: matrix is singular"
    assert not empty.accepted and "no point" in empty.reason
    assert good.accepted and solution.backend == "daqp"


def test_when_every_backend_fails_no_solution_found_carries_every_attempt():
    solver = make_solver("daqp")
    with pytest.raises(NoSolutionFound) as raised:
        solver.solve(infeasible_problem())
    error = raised.value
    expected = ["daqp"] + [name for name in FALLBACK_ORDER if name != "daqp" and name in BACKENDS]
    assert [a.backend for a in error.results] == expected
    assert not any(a.accepted for a in error.results)
    assert error.problem.row_labels == infeasible_problem().row_labels
    assert "soften" in str(error)


def test_solver_names_reset_and_repr():
    solver = make_solver("clarabel", fallback=["daqp", "clarabel"])
    assert solver.names == ("clarabel", "daqp") and solver.name == "clarabel"
    solver.solve(feasible_problem())
    solver.reset()  # the next solve sets up from scratch and still succeeds
    assert solver.solve(feasible_problem()).backend == "clarabel"
    assert "clarabel" in repr(solver)
    assert make_solver("daqp", fallback=False).names == ("daqp",)

