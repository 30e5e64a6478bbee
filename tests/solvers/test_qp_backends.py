"""Every installed QP backend against independent references, infeasibility and warm workspaces.

Tests marked with a backend name are generated once per installed backend
(``available_solvers()``), so a missing package removes its tests instead of failing them.
"""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import NoSolutionFound
from graspqp.optim import QPProblem, soften
from graspqp.solvers import available_solvers, make_solver, solve_qp
from graspqp.bench import enumerate_solution, random_problem, reference_solution

from .problems import infeasible_problem

BACKENDS = available_solvers()


NATIVE = [name for name in ("daqp", "osqp", "clarabel") if name in BACKENDS]

X_TOLERANCE = {
    "daqp": 1e-12, "qpsolvers:daqp": 1e-12, "qpsolvers:quadprog": 1e-12,
    "osqp": 1e-6, "qpsolvers:osqp": 1e-6, "cvxpy:osqp": 1e-6, "qpsolvers:proxqp": 1e-6, "qpsolvers:highs": 1e-6,
    "clarabel": 5e-4, "qpsolvers:clarabel": 5e-4, "qpsolvers:piqp": 5e-4, "cvxpy:clarabel": 5e-4,
}


MIN_PASS_RATE = {name: 1.0 for name in NATIVE}


def _problem_set():
    rng = np.random.default_rng(20261212)
    problems, references = [], []
    # Small problems: the exact optimum by enumerating active sets (no solver involved).
    for m in (0, 2, 4):
        for p in (0, 1):
            for _ in range(3):
                problem = random_problem(rng, 3, m, p=p, box=0.02, condition=1e2)
                try:
                    references.append(enumerate_solution(problem))
                except NoSolutionFound:
                    continue
                problems.append(problem)
    # Step-sized problems (n = 6, 7, 9; 12-24 rows + box): polished, tightly re-checked.
    for n, m in ((6, 12), (7, 16), (9, 24)):
        for _ in range(4):
            problem = random_problem(rng, n, m, box=0.05, condition=1e2)
            problems.append(problem)
            references.append(reference_solution(problem))
    return problems, references


@pytest.fixture(scope="module")
def problem_set():
    problems, references = _problem_set()
    assert len(problems) >= 25
    # The references themselves: the polished ones agree with enumeration where both exist.
    for problem, reference in zip(problems[:6], references[:6]):
        assert np.max(np.abs(reference_solution(problem) - reference)) < 1e-12
    return problems, references


def objective_scale(problem: QPProblem, x: np.ndarray) -> float:
    return abs(float(x @ problem.P @ x)) + abs(float(problem.q @ x)) + 1e-12


@pytest.mark.parametrize("name", BACKENDS)
def test_backend_agrees_with_the_reference(name, problem_set):
    problems, references = problem_set
    solved = 0
    for problem, reference in zip(problems, references):
        try:
            solution = solve_qp(problem, name, fallback=False)
        except NoSolutionFound as error:
            # A rejected answer is the re-check doing its job; it is counted below.
            assert error.results and error.results[0].backend == name and not error.results[0].accepted
            continue
        solved += 1
        assert solution.backend == name and solution.check.passed
        assert solution.primal_residual <= 1e-7
        assert solution.objective == pytest.approx(problem.objective(solution.x), rel=1e-12, abs=1e-18)
        # The re-check lets x sit up to ~1e-7 (its absolute primal tolerance) from the
        # optimum, which on these small objectives (~1e-5) is the 1e-9 absolute term.
        gap = abs(solution.objective - problem.objective(reference))
        assert gap <= 1e-5 * objective_scale(problem, reference) + 1e-9
        assert np.max(np.abs(solution.x - reference)) <= X_TOLERANCE.get(name, 5e-4), name
    assert solved / len(problems) >= MIN_PASS_RATE.get(name, 0.8), f"{name} solved {solved}/{len(problems)}"


@pytest.mark.parametrize("name", BACKENDS)
def test_with_no_active_constraint_the_solution_is_the_unconstrained_minimiser(name):
    rng = np.random.default_rng(7)
    problem = random_problem(rng, 7, 0, box=None, condition=1e2)
    far = QPProblem(problem.P, problem.q, G=rng.standard_normal((10, 7)), h=np.full(10, 10.0),
                    A=None, b=None, lb=-np.ones(7), ub=np.ones(7))
    expected = -np.linalg.solve(problem.P, problem.q)
    for case in (far,):
        solution = solve_qp(case, name, fallback=False)
        assert solution.active == ()
        tolerance = 1e-12 if X_TOLERANCE.get(name, 1) <= 1e-12 else 1e-7
        assert np.max(np.abs(solution.x - expected)) <= tolerance * max(1.0, np.max(np.abs(expected)))


@pytest.mark.parametrize("name", BACKENDS)
def test_an_infeasible_problem_is_rejected_not_returned(name):
    with pytest.raises(NoSolutionFound) as raised:
        solve_qp(infeasible_problem(), name, fallback=False)
    error = raised.value
    assert error.problem is not None and len(error.results) == 1
    attempt = error.results[0]
    assert attempt.backend == name and not attempt.accepted and attempt.reason


@pytest.mark.parametrize("name", BACKENDS)
def test_soften_makes_the_infeasible_problem_solvable_and_names_the_violated_rows(name):
    problem = infeasible_problem()
    softened, slack = soften(problem, "aperture", penalty=1e4, linear_penalty=1.0)
    solution = solve_qp(softened, name, fallback=False)
    x = slack.x(solution)
    # The two aperture rows share the 0.01 conflict; the hard row and bounds hold exactly.
    violated = {v.label: v.amount for v in slack.violations(solution, tol=1e-6)}
    assert set(violated) <= {"aperture:min", "aperture:max"} and violated
    assert sum(violated.values()) == pytest.approx(0.01, abs=1e-5)
    assert problem.G[2] @ x <= problem.h[2] + 1e-9
    assert np.all(np.abs(x) <= 0.1 + 1e-9)


@pytest.mark.parametrize("name", NATIVE)
def test_a_kept_workspace_gives_the_same_answers_as_fresh_solves_on_a_drifting_trajectory(name):
    rng = np.random.default_rng(3)
    base = random_problem(rng, 7, 16, box=0.05, condition=1e2)
    solver = make_solver(name, fallback=False)
    tolerance = X_TOLERANCE[name] * 10
    for k in range(25):
        # Each step moves the data a little, as consecutive control steps do; the shape
        # changes twice (rows dropped and added back) to exercise the rebuild path.
        m = 16 if k % 10 < 7 else 12
        drift = 1e-3 * k
        problem = QPProblem(base.P + drift * np.eye(7), base.q * (1 + drift), base.G[:m] + drift, base.h[:m],
                            lb=base.lb, ub=base.ub)
        kept = solver.solve(problem)
        fresh = solve_qp(problem, name, fallback=False)
        assert kept.backend == name
        assert np.max(np.abs(kept.x - fresh.x)) <= tolerance
