"""The compiled QP re-check against the numpy re-check on the recorded step problems, and its fallbacks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspqp._jit import JIT_SWITCH, numba_enabled
from graspqp.bench.problem_files import load_problems
from graspqp.optim import QPProblem
from graspqp.optim.kkt_compiled import check_qp_compiled, compiled_qp_check
from graspqp.optim.tolerance import DEFAULT_TOLERANCE
from graspqp.solvers import make_solver

STEP_PROBLEMS = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "step_problems.npz"
needs_numba = pytest.mark.skipif(not numba_enabled(), reason="numba is not installed")


@pytest.fixture(scope="module")
def answers():
    problems, _ = load_problems(STEP_PROBLEMS)
    backend = make_solver("daqp", fallback=False).backend(0)
    return [(problem, backend.solve(problem)) for problem in problems]


def _fresh(problem: QPProblem) -> QPProblem:
    return QPProblem(**problem.arrays())  # no cached scales


@needs_numba
def test_compiled_check_agrees_with_numpy_check(answers):
    kernel = compiled_qp_check()
    for problem, answer in answers:
        numpy_check = _fresh(problem).check(answer.x, answer.duals, DEFAULT_TOLERANCE)
        fresh = _fresh(problem)
        check = check_qp_compiled(fresh, answer.x, answer.duals, DEFAULT_TOLERANCE, kernel)
        assert check.passed == numpy_check.passed
        for name in ("slack_up", "slack_lo", "Px"):
            a, b = getattr(check, name), getattr(numpy_check, name)
            finite = np.isfinite(b)
            np.testing.assert_array_equal(np.isfinite(a), finite)
            np.testing.assert_allclose(a[finite], b[finite], rtol=0, atol=1e-12)
        for name in ("xPx", "qx", "primal_residual", "stationarity"):
            assert abs(getattr(check, name) - getattr(numpy_check, name)) <= 1e-12
        assert check.active == numpy_check.active
        assert fresh._scales == _fresh(problem)._scales


@needs_numba
def test_compiled_check_hands_every_failure_to_the_numpy_check(answers):
    kernel = compiled_qp_check()
    problem, answer = next((p, a) for p, a in answers if p.n_ineq)
    wrong = answer.x + 1.0  # far outside the rows and off the optimum
    numpy_check = _fresh(problem).check(wrong, answer.duals, DEFAULT_TOLERANCE)
    check = check_qp_compiled(_fresh(problem), wrong, answer.duals, DEFAULT_TOLERANCE, kernel)
    assert not check.passed and check.reason == numpy_check.reason
    # No multipliers, a point of the wrong shape, no point: the numpy check decides.
    for x, duals in ((answer.x, None), (answer.x[:-1], answer.duals), (None, answer.duals)):
        expected = _fresh(problem).check(x, duals, DEFAULT_TOLERANCE)
        got = check_qp_compiled(_fresh(problem), x, duals, DEFAULT_TOLERANCE, kernel)
        assert (got.passed, got.reason, got.optimality_method) == (expected.passed, expected.reason,
                                                                   expected.optimality_method)


def test_solver_without_numba_keeps_the_numpy_check(monkeypatch, answers):
    monkeypatch.setenv(JIT_SWITCH, "1")
    solver = make_solver("daqp", fallback=False)
    assert solver.prefer_compiled() is False
    problem, _ = answers[0]
    assert solver.solve(_fresh(problem)).check.passed


@needs_numba
def test_solver_with_compiled_check_gives_the_same_steps(answers):
    plain, fast = make_solver("daqp", fallback=False), make_solver("daqp", fallback=False)
    assert fast.prefer_compiled()
    for problem, _ in answers:
        a, b = plain.solve(_fresh(problem)), fast.solve(_fresh(problem))
        np.testing.assert_array_equal(a.x, b.x)
        assert a.active == b.active
