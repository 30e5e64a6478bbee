"""The parser and main(): subcommands and defaults, --help, negative coordinates after
--points, a fast start, and the old entry points kept for one release."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from graspqp.app import cli
from graspqp.app.commands import bench, check, dataset, hand, refine, solvers, validate
from graspqp.app.exits import EXIT_CODES, EXIT_USAGE

from .helpers import REPO, run, run_in_process


def test_help_lists_every_exit_code() -> None:
    result = subprocess.run([sys.executable, "-m", "graspqp.app.cli", "refine", "--help"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0
    for code, meaning in EXIT_CODES.items():
        assert f"{code:>3}  {meaning}" in result.stdout


def test_cli_start_imports_no_plotting_or_heavy_solver_package() -> None:
    probe = "import sys, graspqp.cli; print(sorted(m for m in ('matplotlib', 'cvxpy', 'qpsolvers') if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[]"
    # Nor does the parser, nor the progress bar's tqdm, nor trimesh; the commands load when they run.
    probe = (
        "import sys; from graspqp.app import cli; cli.build_parser().parse_args(['refine']); "
        "cli.build_parser().parse_args(['validate', 'r.json']); "
        "print(sorted(m for m in ('matplotlib', 'cvxpy', 'qpsolvers', 'tqdm', 'trimesh', 'graspqp.app.commands', "
        "'mujoco', 'coacd', 'graspqp.physics') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[]", result.stderr


def test_negative_coordinates_after_points_are_values_not_options() -> None:
    argv = ["check", "sphere:1", "--points", "1,0,0", "-1,0,0", "--mu", "0.3"]
    assert cli.attach_point_values(argv) == ["check", "sphere:1", "--points=1,0,0", "--points=-1,0,0", "--mu", "0.3"]
    args = cli.build_parser().parse_args(cli.attach_point_values(argv))
    assert args.points == ["1,0,0", "-1,0,0"] and args.mu == 0.3
    assert cli.attach_point_values(["check", "sphere:1", "--points"]) == ["check", "sphere:1", "--points"]


def test_each_subcommand_has_its_runner_and_documented_defaults() -> None:
    assert [cli.command_runner(name) for name in cli.COMMANDS] == [refine.run, check.run, solvers.run, bench.run, dataset.run, validate.run,
                                                                     hand.run]
    parser = cli.build_parser()
    args = parser.parse_args(["refine"])
    assert args.command == "refine" and args.object is None
    assert (args.law, args.hand, args.contacts, args.trials, args.seed) == ("exact", "free", 2, cli.DEFAULT_TRIALS, 0)
    assert (args.max_steps, args.tol, args.solver, args.json, args.plot, args.quiet) == (2000, 1e-4, None, None, None, False)
    assert (args.finger_radius, args.mu, args.contact, args.edges) == (cli.DEFAULT_FINGER_RADIUS, cli.DEFAULT_MU, "soft", 8)
    args = parser.parse_args(["check", "sphere:1", "--points=1,0,0", "--points=-1,0,0", "-q"])
    assert args.command == "check" and args.quiet and args.points_json is None and args.trial is None
    args = parser.parse_args(["solvers", "--json", "s.json"])
    assert args.command == "solvers" and args.json == Path("s.json")
    args = parser.parse_args(["refine", "--validate"])
    assert args.validate and (args.preset, args.mass) == ("graspqp", None)
    args = parser.parse_args(["validate", "r.json", "--trials", "2,0"])
    assert args.report == Path("r.json") and args.trials == [2, 0] and args.out is None
    assert (args.preset, args.mass, args.noise_samples, args.seed) == ("graspqp", None, None, 0)
    args = parser.parse_args(["bench", "--backend", "daqp", "--backend", "osqp"])
    assert args.command == "bench" and args.backend == ["daqp", "osqp"]
    assert (args.problems, args.repeats, args.accuracy, args.lp_grasps, args.generate) == (10, 3, "high_accuracy", 20, False)


def test_a_usage_error_is_one_line_with_the_usage_exit_code() -> None:
    code, out, err = run_in_process(["refine", "--no-such-option"])
    assert code == EXIT_USAGE and out == ""
    assert err.splitlines()[-1] == "mesh-grasp: error: unrecognized arguments: --no-such-option (see mesh-grasp --help)"
    code, _, err = run_in_process([])
    assert code == EXIT_USAGE and "the following arguments are required" in err
    code, out, _ = run_in_process(["--help"])
    assert code == 0 and out.startswith("usage: mesh-grasp")


def test_the_old_entry_points_still_run_the_command(tmp_path: Path) -> None:
    import graspqp.cli
    import graspqp.plots
    import graspqp.report
    from graspqp.app import plots, report

    assert graspqp.cli.main is cli.main and graspqp.cli.EXIT_CODES is EXIT_CODES
    assert graspqp.report.validate_report is report.validate_report and graspqp.plots.plot_refinement is plots.plot_refinement
    expected = run("solvers", cwd=tmp_path)
    for module in ("graspqp.cli", "graspqp"):
        result = run("solvers", cwd=tmp_path, module=module)
        assert result.returncode == 0 and result.stdout == expected.stdout, (module, result.stderr)


def test_the_installed_command_is_the_new_main() -> None:
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["scripts"]["mesh-grasp"] == "graspqp.app.entry:main"  # its signal handlers come first
    assert any(requirement.startswith("tqdm") for requirement in project["dependencies"])
