"""Every installed QP backend against independent references, the re-check and the fallback.

Tests marked with a backend name are generated once per installed backend
(``available_solvers()``), so a missing package removes its tests instead of failing them.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from graspqp.errors import InvalidInputError, NoSolutionFound, SolverNotAvailable, UnknownNameError
from graspqp.qp import QPProblem, soften
from graspqp.solvers import (
    FALLBACK_ORDER,
    Backend,
    BackendAnswer,
    QPSolver,
    available_solvers,
    default_solver,
    make_backend,
    make_solver,
    register_backend,
    solve_qp,
)
from graspqp.bench import (
    drifting_problems,
    enumerate_solution,
    load_problems,
    measure_backend,
    random_problem,
    reference_solution,
    save_problems,
    shifted_geometric_mean,
)
from graspqp.solvers.registry import _REGISTRY

BACKENDS = available_solvers()
NATIVE = [name for name in ("daqp", "osqp", "clarabel") if name in BACKENDS]

# How far an accepted answer may be from the reference, ‖x − x*‖∞, per algorithm family.
# Active-set methods solve the KKT system of the optimal active set: rounding only. ADMM
# (osqp) and the proximal methods stop at eps 1e-9 on residuals. Interior-point answers
# pass the re-check (objective-optimal to ~1e-6 relative) but on a degenerate face their x
# converges like the square root of the gap, so they get the loosest bound.
X_TOLERANCE = {
    "daqp": 1e-12, "qpsolvers:daqp": 1e-12, "qpsolvers:quadprog": 1e-12,
    "osqp": 1e-6, "qpsolvers:osqp": 1e-6, "cvxpy:osqp": 1e-6, "qpsolvers:proxqp": 1e-6, "qpsolvers:highs": 1e-6,
    "clarabel": 5e-4, "qpsolvers:clarabel": 5e-4, "qpsolvers:piqp": 5e-4, "cvxpy:clarabel": 5e-4,
}
# Share of the test problems a backend must solve (answers passing the re-check).
# The natives, one of which is the default, must solve every one.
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


# --------------------------------------------------------------------------- per backend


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


def infeasible_problem() -> QPProblem:
    """Aperture-like conflict: x₀ ≥ 0.03 (object width) but x₀ ≤ 0.02 (max opening)."""
    return QPProblem(
        np.eye(3), [0.01, 0.0, 0.0], G=np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]]), h=[-0.03, 0.02, 0.05],
        lb=-0.1 * np.ones(3), ub=0.1 * np.ones(3), row_labels=("aperture:min", "aperture:max", "collision:palm"),
    )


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


# --------------------------------------------------------------------------- fallback and re-check


class WrongPointBackend(Backend):
    """Claims success with a point that is off by 1e-3 (and the right shape)."""

    name = "fake:wrong"

    def __init__(self) -> None:
        self.calls = 0

    def solve(self, problem: QPProblem) -> BackendAnswer:
        self.calls += 1
        exact = make_backend("daqp").solve(problem)
        return BackendAnswer(x=exact.x + 1e-3, status="solved", duals=exact.duals)


class RaisingBackend(Backend):
    name = "fake:raises"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        raise ValueError("matrix is singular")


class NoPointBackend(Backend):
    name = "fake:none"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        return BackendAnswer(x=None, status="solved")


def feasible_problem() -> QPProblem:
    return random_problem(np.random.default_rng(11), 7, 16, box=0.05)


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


def test_default_solver_is_installed_and_solves():
    name = default_solver()
    assert name in BACKENDS
    if "daqp" in BACKENDS:
        assert name == "daqp"
    solution = solve_qp(feasible_problem())
    assert solution.backend == name and not solution.fell_back
    assert solution.build_time >= 0 and solution.solve_time > 0 and solution.total_time >= solution.solve_time


def test_unknown_and_uninstalled_names_and_bad_problems():
    with pytest.raises(UnknownNameError) as raised:
        make_solver("gurobi")
    assert "daqp" in str(raised.value)
    with pytest.raises(UnknownNameError):
        solve_qp(feasible_problem(), "nosuch")
    register_backend("fake:missing", NoPointBackend, installed=lambda: False)
    try:
        assert "fake:missing" not in available_solvers()
        with pytest.raises(SolverNotAvailable):
            make_backend("fake:missing")
        # In a chain, an uninstalled backend is a rejected attempt, not an error.
        solution = QPSolver(["fake:missing", "daqp"]).solve(feasible_problem())
        assert solution.attempts[0].status == "not available"
    finally:
        del _REGISTRY["fake:missing"]
    with pytest.raises(InvalidInputError):
        QPSolver(["daqp"]).solve("not a problem")
    with pytest.raises(InvalidInputError):
        QPSolver([])


def test_importing_the_package_loads_no_solver():
    code = (
        "import sys, graspqp.solvers, graspqp.qp; "
        "heavy = [m for m in ('cvxpy', 'qpsolvers', 'daqp', 'osqp', 'clarabel', 'proxsuite', 'piqp', 'highspy') "
        "if m in sys.modules]; print(heavy); sys.exit(1 if heavy else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr


# --------------------------------------------------------------------------- compare module


def test_problem_sets_round_trip(tmp_path):
    problems = [infeasible_problem(), feasible_problem(), QPProblem(np.eye(2), [1, 2], A=[[1.0, 1.0]], b=[0.0])]
    path = save_problems(tmp_path / "set.npz", problems, meta={"source": "test"})
    loaded, meta = load_problems(path)
    assert meta == {"source": "test"} and len(loaded) == 3
    for original, copy in zip(problems, loaded):
        for name in ("P", "q", "G", "h", "A", "b", "lb", "ub"):
            a, b = getattr(original, name), getattr(copy, name)
            assert (a is None and b is None) or np.array_equal(a, b)
        assert original.row_labels == copy.row_labels
    with pytest.raises(InvalidInputError):
        load_problems(tmp_path / "missing.npz")


def test_measure_backend_counts_only_answers_that_pass_the_recheck():
    problems = [feasible_problem(), random_problem(np.random.default_rng(5), 6, 12)]
    references = [reference_solution(p) for p in problems]
    good = measure_backend("daqp", problems, repeats=2, references=references)
    assert good.passed == 2 and good.success_rate == 1.0 and good.max_distance < 1e-12
    assert 0 < good.solve_median <= good.build_solve_median <= good.checked_median
    bad = measure_backend(WrongPointBackend(), problems, repeats=1, references=references)
    assert bad.passed == 0 and len(bad.failures) == 2
    assert all("not optimal" in f.reason or "infeasible" in f.reason for f in bad.failures)


def test_drifting_problems_keep_their_shape_and_move_a_little():
    problems = drifting_problems(np.random.default_rng(2), 7, 10, 8)
    assert len(problems) == 8
    assert {(p.n, p.n_ineq, p.stacked.n_box) for p in problems} == {(7, 10, 7)}
    steps = [np.max(np.abs(b.G - a.G)) for a, b in zip(problems, problems[1:])]
    assert 0 < max(steps) < 0.2
    solver = make_solver("daqp", fallback=False)
    assert all(solver.solve(p).backend == "daqp" for p in problems)


def test_solver_names_reset_and_repr():
    solver = make_solver("clarabel", fallback=["daqp", "clarabel"])
    assert solver.names == ("clarabel", "daqp") and solver.name == "clarabel"
    solver.solve(feasible_problem())
    solver.reset()  # the next solve sets up from scratch and still succeeds
    assert solver.solve(feasible_problem()).backend == "clarabel"
    assert "clarabel" in repr(solver)
    assert make_solver("daqp", fallback=False).names == ("daqp",)


def test_shifted_geometric_mean():
    assert shifted_geometric_mean([1.0, 1.0], shift=0.0) == pytest.approx(1.0)
    assert shifted_geometric_mean([1.0, 4.0], shift=0.0) == pytest.approx(2.0)
    assert shifted_geometric_mean([0.0, 0.0], shift=1.0) == pytest.approx(0.0)
