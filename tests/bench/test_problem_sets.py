"""The recorded problem sets load, are consistent, round-trip, and every installed backend solves them."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from graspqp.bench import (
    DATA_DIRECTORY,
    PROBLEM_SET_FILES,
    load_problem_sets,
    quiet_stdout,
    save_problem_set,
    select_step_problems,
)
from graspqp.optim import QPProblem
from graspqp.solvers import available_solvers, make_backend

REPO = Path(__file__).resolve().parents[2]

#: Known limitations, measured in benchmarks/results/solvers.md; each must still fail the
#: re-check (strict): if the solver improves, the entry goes.
KNOWN_FAILURES = {
    ("qpsolvers:highs", "experiment1"): "HiGHS's QP solver leaves components of ~1e-5 at 0 on bound-only "
                                        "steps and says solved (30 of 100 pass in the report)",
}


def test_the_data_directory_is_the_repositorys():
    assert DATA_DIRECTORY == REPO / "benchmarks" / "data"


def test_every_recorded_problem_set_is_there_and_consistent(recorded):
    assert set(recorded) == set(PROBLEM_SET_FILES)
    for name, problem_set in recorded.items():
        problems, meta = problem_set.problems, problem_set.meta
        assert 50 <= len(problems) <= 200, name
        assert all(isinstance(p, QPProblem) for p in problems)
        assert len(meta["kinds"]) == len(meta["trials"]) == len(problems)
        assert set(meta["kinds"]) <= {"free", "binding", "relaxed"}
        assert meta["trials"] == sorted(meta["trials"]), "problems are kept in recorded order"
        assert meta["final_grasps"], name
        for grasp_set in problem_set.grasp_sets():
            assert grasp_set.points.shape == grasp_set.normals.shape
            assert np.allclose(np.linalg.norm(grasp_set.normals, axis=-1), 1.0)
    # The gripper sets pose inequality rows (collision limits), Experiment 1 only bounds.
    assert all(p.n_ineq > 0 for p in recorded["towel_roll"].problems + recorded["bottles"].problems)
    assert all(p.n_ineq == 0 and p.stacked.n_box for p in recorded["experiment1"].problems)
    assert any(k == "relaxed" for k in recorded["bottles"].meta["kinds"])
    total = sum((REPO / "benchmarks" / "data" / f).stat().st_size for f in PROBLEM_SET_FILES.values())
    assert total < 3 * 2**20


def _backend_cases():
    for name in available_solvers():
        for set_name in PROBLEM_SET_FILES:
            reason = KNOWN_FAILURES.get((name, set_name))
            marks = [pytest.mark.xfail(reason=reason, strict=True)] if reason else []
            yield pytest.param(name, set_name, marks=marks, id=f"{name}-{set_name}")


@pytest.mark.parametrize("name, set_name", list(_backend_cases()))
def test_every_backend_solves_recorded_problems_and_passes_the_recheck(name, set_name, recorded):
    backend = make_backend(name)
    with quiet_stdout():
        for problem in recorded[set_name].subset(3).problems:
            answer = backend.solve(problem)
            check = problem.check(answer.x, answer.duals)
            assert check.passed, f"{name} on {set_name}: {answer.status}: {check.reason}"


def test_select_step_problems_keeps_order_and_drops_steps_that_no_longer_move():
    def problem(size: float) -> QPProblem:
        return QPProblem(np.eye(2), np.array([size, -size]), lb=-np.ones(2), ub=np.ones(2))

    sizes = [1.0, 0.5, 0.2, 1e-6, 1e-7]
    results = [SimpleNamespace(step_records=SimpleNamespace(problems=[problem(s) for s in sizes], binding=[()] * 5,
                                                            slack=[{}] * 5)) for _ in range(3)]
    results[1].step_records.binding = [("collision:palm/object",)] * 5
    chosen, trials, kinds = select_step_problems(results, 6, rng=0)
    assert len(chosen) == 6
    assert all(float(np.abs(p.q).max()) >= 1e-3 for p in chosen)
    assert trials == sorted(trials)
    assert kinds.count("binding") == 3 and set(kinds) == {"binding", "free"}
    everything, _, _ = select_step_problems(results, 100, rng=0)
    assert len(everything) == 9  # the three moving steps of each trial


def test_a_problem_set_round_trips_with_its_metadata(recorded, tmp_path):
    original = recorded["towel_roll"].subset(5)
    path = save_problem_set(tmp_path / PROBLEM_SET_FILES["towel_roll"], original)
    loaded = load_problem_sets(tmp_path)["towel_roll"]
    assert len(loaded.problems) == 5 and loaded.source == str(path)
    assert loaded.meta["kinds"] == original.meta["kinds"]
    for a, b in zip(original.problems, loaded.problems):
        assert np.array_equal(a.G, b.G) and a.labels == b.labels
    assert load_problem_sets(tmp_path / "missing") == {}
