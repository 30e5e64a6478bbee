"""graspqp.solvers.compare: problem sets on disk, measured backends, drifting problems, the mean."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError
from graspqp.optim import QPProblem
from graspqp.solvers import make_solver
from graspqp.solvers.compare import (
    drifting_problems,
    load_problems,
    measure_backend,
    random_problem,
    reference_solution,
    save_problems,
    shifted_geometric_mean,
)

from .problems import WrongPointBackend, feasible_problem, infeasible_problem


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
    assert all("not optimal" in reason or "infeasible" in reason for _, reason in bad.failures)


def test_drifting_problems_keep_their_shape_and_move_a_little():
    problems = drifting_problems(np.random.default_rng(2), 7, 10, 8)
    assert len(problems) == 8
    assert {(p.n, p.n_ineq, p.stacked.n_box) for p in problems} == {(7, 10, 7)}
    steps = [np.max(np.abs(b.G - a.G)) for a, b in zip(problems, problems[1:])]
    assert 0 < max(steps) < 0.2
    solver = make_solver("daqp", fallback=False)
    assert all(solver.solve(p).backend == "daqp" for p in problems)


def test_shifted_geometric_mean():
    assert shifted_geometric_mean([1.0, 1.0], shift=0.0) == pytest.approx(1.0)
    assert shifted_geometric_mean([1.0, 4.0], shift=0.0) == pytest.approx(2.0)
    assert shifted_geometric_mean([0.0, 0.0], shift=1.0) == pytest.approx(0.0)
