"""The solver comparison (graspqp.bench) and ``mesh-grasp bench``: the recorded problem sets load
and every installed backend solves some of them, success counts only re-checked answers, the
command end to end (table, JSON, exit codes), and the fallback without the repository's data."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import graspqp.solvers
from graspqp import bench, cli
from graspqp.errors import UnknownNameError
from graspqp.optim import QPProblem
from graspqp.solvers import available_solvers, make_backend
from graspqp.solvers.base import Backend, BackendAnswer

REPO = Path(__file__).resolve().parent.parent
QP_ROW_KEYS = {"backend", "accuracy", "problems", "passed", "success_rate", "solve_sgm", "build_solve_sgm", "slowdown",
               "worst_primal_residual", "max_distance", "per_set", "settings"}
LP_ROW_KEYS = {"backend", "lps", "passed", "success_rate", "solve_sgm", "build_solve_sgm", "worst_residual",
               "max_margin_distance"}

#: Known limitations, measured in benchmarks/results/solvers.md; each must still fail the
#: re-check (strict): if the solver improves, the entry goes.
KNOWN_FAILURES = {
    ("qpsolvers:highs", "experiment1"): "HiGHS's QP solver leaves components of ~1e-5 at 0 on bound-only "
                                        "steps and says solved (30 of 100 pass in the report)",
}


@pytest.fixture(scope="module")
def recorded() -> dict[str, bench.ProblemSet]:
    return bench.load_problem_sets()


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


# --------------------------------------------------------------------------- recorded problem sets


def test_every_recorded_problem_set_is_there_and_consistent(recorded):
    assert set(recorded) == set(bench.PROBLEM_SET_FILES)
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
    total = sum((REPO / "benchmarks" / "data" / f).stat().st_size for f in bench.PROBLEM_SET_FILES.values())
    assert total < 3 * 2**20


def _backend_cases():
    for name in available_solvers():
        for set_name in bench.PROBLEM_SET_FILES:
            reason = KNOWN_FAILURES.get((name, set_name))
            marks = [pytest.mark.xfail(reason=reason, strict=True)] if reason else []
            yield pytest.param(name, set_name, marks=marks, id=f"{name}-{set_name}")


@pytest.mark.parametrize("name, set_name", list(_backend_cases()))
def test_every_backend_solves_recorded_problems_and_passes_the_recheck(name, set_name, recorded):
    backend = make_backend(name)
    with bench.quiet_stdout():
        for problem in recorded[set_name].subset(3).problems:
            answer = backend.solve(problem)
            check = problem.check(answer.x, answer.duals)
            assert check.passed, f"{name} on {set_name}: {answer.status}: {check.reason}"


# --------------------------------------------------------------------------- settings and counting


def make_bench_backend_settings(name: str, accuracy: str) -> dict:
    return bench.make_bench_backend(name, accuracy).settings


def test_accuracy_levels_use_the_solvers_own_or_graspqps_tolerances():
    assert make_bench_backend_settings("osqp", "high_accuracy")["eps_abs"] == 1e-9
    default = make_bench_backend_settings("osqp", "default")
    assert "eps_abs" not in default and default["verbose"] is False
    assert make_bench_backend_settings("daqp", "default") == {}
    assert bench.make_bench_backend("qpsolvers:piqp", "default").options == {}
    assert bench.make_bench_backend("qpsolvers:piqp", "high_accuracy").options["eps_duality_gap_abs"] == 1e-18
    with pytest.raises(UnknownNameError):
        bench.backend_settings("daqp", "medium")
    for name in available_solvers():
        assert bench.default_tolerances(name) != "?", name


class WrongPointBackend(Backend):
    """Says "solved" and returns a point off by 1e-3 from the unconstrained minimiser."""

    name = "wrong"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        x = np.linalg.lstsq(problem.P, -problem.q, rcond=None)[0] + 1e-3
        return BackendAnswer(x=x, status="solved", solve_time=1e-6)


def test_success_counts_only_answers_that_pass_the_recheck(recorded, monkeypatch):
    original = bench.make_bench_backend
    monkeypatch.setattr(bench, "make_bench_backend",
                        lambda name, accuracy: WrongPointBackend() if name == "wrong" else original(name, accuracy))
    sets = {name: s.subset(4) for name, s in recorded.items()}
    rows = {r.backend: r for r in bench.qp_comparison(sets, ["daqp", "wrong"], ("high_accuracy",), repeats=1)}
    assert rows["daqp"].passed == rows["daqp"].problems == 12
    assert rows["daqp"].max_distance < 1e-6
    wrong = rows["wrong"]
    assert wrong.passed == 0 and wrong.success_rate == 0.0
    assert wrong.failures and all("solved:" in f for f in wrong.failures)
    # Its solve time is faster than daqp's, but failures count at the time limit.
    assert wrong.solve_sgm < rows["daqp"].solve_sgm
    assert rows["daqp"].slowdown == pytest.approx(1.0)
    assert wrong.slowdown > 10.0
    assert wrong.penalized_sgm == pytest.approx(bench.FAILURE_TIME)


class OverclaimingLPBackend:
    """Claims an optimum at a point with t larger than min λ (infeasible)."""

    name = "overclaiming"

    def solve(self, lp):
        m = lp.num_wrenches
        x = np.concatenate([np.full(m, 1.0 / m), [2.0 / m]])
        return BackendAnswer(x=x, status="optimal", duals=np.full(m, 1.0 / m), optimal=True)


def test_lp_success_counts_only_answers_that_pass_the_recheck(monkeypatch):
    import graspqp.solvers as backends

    original = backends.get_backend
    monkeypatch.setattr(backends, "get_backend",
                        lambda name: OverclaimingLPBackend() if name == "overclaiming" else original(name))
    grasps = [bench.random_grasps(12, 2, seed=1), bench.random_grasps(12, 3, seed=2)]
    rows, summary = bench.closure_comparison(grasps, ["daqp", "overclaiming"], repeats=1)
    daqp, wrong = rows
    assert daqp.passed == daqp.lps == sum(s["lps"] for s in summary.values()) > 0
    assert daqp.max_margin_distance == 0.0  # daqp is its own reference here
    assert wrong.passed == 0 and wrong.worst_residual > 1e-3
    assert wrong.slowdown > daqp.slowdown


def test_rates_never_round_a_failure_up_to_100_percent():
    assert bench._rate(299, 300) == "299/300 (99.7%)"
    assert bench._rate(1999, 2000) == "1999/2000 (99.9%)"
    assert bench._rate(300, 300) == "300/300 (100%)"
    assert bench._rate(0, 5) == "0/5 (0%)"


def test_select_step_problems_keeps_order_and_drops_steps_that_no_longer_move():
    def problem(size: float) -> QPProblem:
        return QPProblem(np.eye(2), np.array([size, -size]), lb=-np.ones(2), ub=np.ones(2))

    sizes = [1.0, 0.5, 0.2, 1e-6, 1e-7]
    results = [SimpleNamespace(step_records=SimpleNamespace(problems=[problem(s) for s in sizes], binding=[()] * 5,
                                                            slack=[{}] * 5)) for _ in range(3)]
    results[1].step_records.binding = [("collision:palm/object",)] * 5
    chosen, trials, kinds = bench.select_step_problems(results, 6, rng=0)
    assert len(chosen) == 6
    assert all(float(np.abs(p.q).max()) >= 1e-3 for p in chosen)
    assert trials == sorted(trials)
    assert kinds.count("binding") == 3 and set(kinds) == {"binding", "free"}
    everything, _, _ = bench.select_step_problems(results, 100, rng=0)
    assert len(everything) == 9  # the three moving steps of each trial


def test_a_problem_set_round_trips_with_its_metadata(recorded, tmp_path):
    original = recorded["towel_roll"].subset(5)
    path = bench.save_problem_set(tmp_path / bench.PROBLEM_SET_FILES["towel_roll"], original)
    loaded = bench.load_problem_sets(tmp_path)["towel_roll"]
    assert len(loaded.problems) == 5 and loaded.source == str(path)
    assert loaded.meta["kinds"] == original.meta["kinds"]
    for a, b in zip(original.problems, loaded.problems):
        assert np.array_equal(a.G, b.G) and a.labels == b.labels
    assert bench.load_problem_sets(tmp_path / "missing") == {}


# --------------------------------------------------------------------------- mesh-grasp bench


def test_mesh_grasp_bench_end_to_end(tmp_path):
    report_path = tmp_path / "bench.json"
    result = subprocess.run(
        [sys.executable, "-m", "graspqp.cli", "bench", "--problems", "2", "--repeats", "1", "--lp-grasps", "3",
         "--json", str(report_path)],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    lines = result.stdout.splitlines()
    assert "recorded problem sets" in lines[0]
    header = next(line for line in lines if line.startswith("backend"))
    assert "build+solve us" in header and "success" in header
    for name in available_solvers():
        assert any(line.startswith(name + " ") for line in lines), name
    assert any(line.startswith("LP backend") for line in lines)
    assert "Running HiGHS" not in result.stdout  # solver chatter kept off the table
    report = json.loads(report_path.read_text())
    assert report["command"] == "bench"
    assert set(report["problem_sets"]) == set(bench.PROBLEM_SET_FILES)
    assert [row["backend"] for row in report["qp"]] == list(available_solvers())
    for row in report["qp"]:
        assert QP_ROW_KEYS <= set(row)
        assert row["problems"] == 6 and 0 <= row["passed"] <= 6
        assert row["accuracy"] == "high_accuracy"
    assert report["lp"] and all(LP_ROW_KEYS <= set(row) for row in report["lp"])
    assert report["default_solver"] in available_solvers()
    assert not list(tmp_path.glob(".bench.json.*"))  # no temporary file left


def test_mesh_grasp_bench_bad_options_exit_with_the_documented_codes(tmp_path, monkeypatch):
    code, out, err = run_cli(["bench", "--problems", "0"])
    assert code == cli.EXIT_USAGE and "--problems" in err and out == ""
    code, _, err = run_cli(["bench", "--accuracy", "medium"])
    assert code == cli.EXIT_USAGE and "--accuracy" in err
    code, _, err = run_cli(["bench", "--backend", "no-such-solver"])
    assert code == cli.EXIT_USAGE and "unknown --backend 'no-such-solver'" in err and len(err.splitlines()) == 1
    target = tmp_path / "missing" / "bench.json"
    code, _, err = run_cli(["bench", "--json", str(target)])
    assert code == cli.EXIT_OUTPUT and "does not exist" in err and not target.parent.exists()
    monkeypatch.setattr(graspqp.solvers, "available_solvers", lambda: ("daqp",))
    code, _, err = run_cli(["bench", "--backend", "osqp"])
    assert code == cli.EXIT_SOLVER and "not installed" in err
    assert "bench" in cli.build_parser().format_help()


def test_mesh_grasp_bench_without_the_repository_data_generates_problems(tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "_DATA_DIR", tmp_path / "no-data")
    report_path = tmp_path / "bench.json"
    code, out, err = run_cli(["bench", "--problems", "3", "--repeats", "1", "--lp-grasps", "0", "--backend", "daqp",
                              "--json", str(report_path)])
    assert code == cli.EXIT_OK, err
    assert "generated on the fly" in out and "not found" in out
    report = json.loads(report_path.read_text())
    assert set(report["problem_sets"]) == {"experiment1", "towel_roll"}
    assert all(s["source"] == "generated on the fly" for s in report["problem_sets"].values())
    (row,) = report["qp"]
    assert row["backend"] == "daqp" and row["passed"] == row["problems"] == 6
    assert report["lp"] == []


def test_generated_problem_sets_are_real_step_problems():
    sets = bench.generate_problem_sets(seed=1, count=8, trials=1, max_steps=200)
    roll = sets["towel_roll"]
    assert 0 < len(roll.problems) <= 8 and all(p.n == 7 and p.n_ineq > 0 for p in roll.problems)
    assert len(sets["experiment1"].problems) == 8 and all(p.n == 6 for p in sets["experiment1"].problems)
    assert sets["experiment1"].grasp_sets()[0].points.shape == (3, 2, 3)
