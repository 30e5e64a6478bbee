"""``mesh-grasp bench`` over :func:`graspqp.bench.quick_bench`: the command end to end (table,
JSON, exit codes), and the fallback to generated problems without the repository's data."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys

import pytest

import graspqp.solvers
from graspqp.app.cli import build_parser, main
from graspqp.app.exits import EXIT_OK, EXIT_OUTPUT, EXIT_SOLVER, EXIT_USAGE
from graspqp.bench import PROBLEM_SET_FILES, problem_sets, quick_bench
from graspqp.errors import InvalidInputError, UnknownNameError
from graspqp.solvers import available_solvers

QP_ROW_KEYS = {"backend", "accuracy", "problems", "passed", "success_rate", "solve_sgm", "build_solve_sgm", "slowdown",
               "worst_primal_residual", "max_distance", "per_set", "settings"}
LP_ROW_KEYS = {"backend", "lps", "passed", "success_rate", "solve_sgm", "build_solve_sgm", "worst_residual",
               "max_margin_distance"}


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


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
    assert set(report["problem_sets"]) == set(PROBLEM_SET_FILES)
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
    assert code == EXIT_USAGE and "--problems" in err and out == ""
    code, _, err = run_cli(["bench", "--accuracy", "medium"])
    assert code == EXIT_USAGE and "--accuracy" in err
    code, _, err = run_cli(["bench", "--backend", "no-such-solver"])
    assert code == EXIT_USAGE and "unknown --backend 'no-such-solver'" in err and len(err.splitlines()) == 1
    target = tmp_path / "missing" / "bench.json"
    code, _, err = run_cli(["bench", "--json", str(target)])
    assert code == EXIT_OUTPUT and "does not exist" in err and not target.parent.exists()
    monkeypatch.setattr(graspqp.solvers, "available_solvers", lambda: ("daqp",))
    code, _, err = run_cli(["bench", "--backend", "osqp"])
    assert code == EXIT_SOLVER and "not installed" in err
    assert "bench" in build_parser().format_help()


def test_mesh_grasp_bench_without_the_repository_data_generates_problems(tmp_path, monkeypatch):
    monkeypatch.setattr(problem_sets, "DATA_DIRECTORY", tmp_path / "no-data")
    report_path = tmp_path / "bench.json"
    code, out, err = run_cli(["bench", "--problems", "3", "--repeats", "1", "--lp-grasps", "0", "--backend", "daqp",
                              "--json", str(report_path)])
    assert code == EXIT_OK, err
    assert "generated on the fly" in out and "not found" in out
    report = json.loads(report_path.read_text())
    assert set(report["problem_sets"]) == {"experiment1", "towel_roll"}
    assert all(s["source"] == "generated on the fly" for s in report["problem_sets"].values())
    (row,) = report["qp"]
    assert row["backend"] == "daqp" and row["passed"] == row["problems"] == 6
    assert report["lp"] == []


def test_quick_bench_checks_its_arguments():
    with pytest.raises(UnknownNameError, match="no-such-solver"):
        quick_bench(backends=["no-such-solver"])
    with pytest.raises(UnknownNameError, match="medium"):
        quick_bench(accuracies=["medium"])
    with pytest.raises(InvalidInputError, match="repeats"):
        quick_bench(repeats=0)
