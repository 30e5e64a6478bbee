"""Exit codes: every error case gives its code and one line, and leaves no output behind."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from graspqp.app import cli, exits
from graspqp.app.exits import EXIT_CODES, EXIT_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_SOLVER, EXIT_USAGE, CommandError, exit_for
from graspqp.errors import InvalidInputError, MeshError, NoSolutionFound, SolverNotAvailable
from graspqp.physics import PhysicsNotAvailable

from .helpers import leftovers, run_in_process

# (name, arguments, exit code, a fragment of the message)
ERROR_CASES = [
    ("missing file", ["refine", "{meshes}/nothing_here.stl"], EXIT_INPUT, "not found"),
    ("unreadable mesh", ["refine", "{meshes}/garbage.stl"], EXIT_INPUT, "garbage.stl"),
    ("empty mesh", ["refine", "{meshes}/empty.stl"], EXIT_INPUT, "empty.stl"),
    ("unrepairable mesh", ["refine", "{meshes}/tube.stl"], EXIT_INPUT, "not watertight"),
    ("bad spec numbers", ["refine", "sphere:abc"], EXIT_INPUT, "must be numbers"),
    ("bad spec kind", ["refine", "blob:1,2"], EXIT_INPUT, "unknown object spec kind 'blob'"),
    ("negative size", ["refine", "cylinder:0.05,-1"], EXIT_INPUT, "> 0"),
    ("NaN in --points", ["check", "sphere:0.05", "--points", "nan,0,0", "0,0,0.06"], EXIT_INPUT, "NaN"),
    ("one point", ["check", "sphere:0.05", "--points", "0.06,0,0"], EXIT_INPUT, "at least two contacts"),
    ("short point", ["check", "sphere:0.05", "--points", "0.06,0", "0,0,1"], EXIT_INPUT, "x,y,z"),
    ("no points", ["check", "sphere:0.05"], EXIT_USAGE, "exactly one of --points"),
    ("3 contacts on the gripper", ["refine", "sphere:0.05", "--hand", "gripper", "--contacts", "3"], EXIT_USAGE, "two fingers"),
    ("gripper fingertips too thin", ["refine", "sphere:0.05", "--hand", "gripper", "--finger-radius", "0.005"], EXIT_USAGE, "link_thickness"),
    ("object too large for the gripper", ["refine", "sphere:1", "--hand", "gripper"], EXIT_INPUT, "aperture range"),
    ("unknown solver", ["refine", "sphere:0.05", "--solver", "nope"], EXIT_USAGE, "unknown --solver 'nope'"),
    ("zero trials", ["refine", "sphere:0.05", "--trials", "0"], EXIT_USAGE, "--trials"),
    ("NaN tolerance", ["refine", "sphere:0.05", "--tol", "nan"], EXIT_USAGE, "--tol"),
    ("unknown law", ["refine", "sphere:0.05", "--law", "fast"], EXIT_USAGE, "invalid choice: 'fast'"),
    ("box with point contacts", ["refine", "box:0.1,0.1,0.1", "--finger-radius", "0"], EXIT_INPUT, "rounded fingertip"),
]


def _error_argv(arguments: list[str], meshes: Path, directory: Path) -> list[str]:
    argv = [a.format(meshes=meshes) for a in arguments] + ["--json", str(directory / "out.json")]
    return argv + ["--plot", str(directory / "out.png")]


@pytest.mark.parametrize("name, arguments, code, fragment", ERROR_CASES, ids=[case[0] for case in ERROR_CASES])
def test_each_error_gives_its_exit_code_one_line_and_no_output(bad_meshes, tmp_path, name, arguments, code, fragment) -> None:
    seen, out, err = run_in_process(_error_argv(arguments, bad_meshes, tmp_path))
    assert seen == code, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "error:" in lines[0] and fragment in lines[0]
    assert "Traceback" not in err
    assert leftovers(tmp_path) == []


# One case per exit code, through a real process: its exit status and stderr are main()'s.
END_TO_END_ERRORS = ["missing file", "NaN in --points", "3 contacts on the gripper", "zero trials"]


def test_errors_end_to_end_exit_with_one_line_and_no_output(bad_meshes: Path, tmp_path_factory: pytest.TempPathFactory) -> None:
    cases = {case[0]: case for case in ERROR_CASES}
    processes = []
    for name in END_TO_END_ERRORS:
        _, arguments, code, fragment = cases[name]
        directory = tmp_path_factory.mktemp("error")
        command = [sys.executable, "-m", "graspqp.app.cli", *_error_argv(arguments, bad_meshes, directory)]
        process = subprocess.Popen(command, cwd=directory, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        processes.append((name, code, fragment, directory, process))
    for name, code, fragment, directory, process in processes:  # run concurrently, checked in turn
        stdout, stderr = process.communicate(timeout=120)
        assert process.returncode == code, (name, stdout, stderr)
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and fragment in lines[0] and "Traceback" not in stderr, (name, stderr)
        assert leftovers(directory) == [], name


def test_every_exit_code_is_its_own_and_documented() -> None:
    codes = [exits.EXIT_OK, EXIT_INTERNAL, EXIT_USAGE, EXIT_INPUT, EXIT_SOLVER, exits.EXIT_OUTPUT, EXIT_INTERRUPTED,
             exits.EXIT_BROKEN_PIPE, exits.EXIT_TERMINATED]
    assert list(EXIT_CODES) == codes and len(set(codes)) == len(codes)
    assert all(EXIT_CODES[code] for code in codes)
    assert CommandError("bad", EXIT_USAGE).code == EXIT_USAGE and str(CommandError("bad", EXIT_USAGE)) == "bad"


@pytest.mark.parametrize(
    "error, message, code",
    [
        (CommandError("no such option", EXIT_USAGE), "no such option", EXIT_USAGE),
        (NoSolutionFound("every answer failed the re-check"), "solver failure: every answer failed the re-check", EXIT_SOLVER),
        (SolverNotAvailable("osqp", "its package is not installed"), "solver failure: ", EXIT_SOLVER),
        (MeshError("mesh.stl is empty"), "mesh.stl is empty", EXIT_INPUT),
        (InvalidInputError("radius must be > 0"), "radius must be > 0", EXIT_INPUT),
        (KeyboardInterrupt(), "interrupted", EXIT_INTERRUPTED),
        (RuntimeError("boom"), "internal error: RuntimeError: boom (a bug", EXIT_INTERNAL),
        (PhysicsNotAvailable("mujoco", "No module named 'mujoco'"), "graspqp.physics needs the 'mujoco' package", EXIT_USAGE),
    ],
    ids=["command", "no solution", "not installed", "mesh", "input", "ctrl-c", "bug", "no physics extra"],
)
def test_each_exception_maps_to_one_line_and_one_code(error: BaseException, message: str, code: int) -> None:
    said, seen = exit_for(error)
    assert seen == code and said.startswith(message)


def test_a_bug_shows_its_traceback_only_when_asked(monkeypatch: pytest.MonkeyPatch) -> None:
    from graspqp.app.commands import solvers

    def broken(*args: object) -> int:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(solvers, "run", broken)
    code, out, err = run_in_process(["solvers"])
    assert code == EXIT_INTERNAL and err.strip().splitlines() == [
        "mesh-grasp: error: internal error: ZeroDivisionError: a bug (a bug; MESH_GRASP_TRACEBACK=1 shows where)"
    ]
    monkeypatch.setenv("MESH_GRASP_TRACEBACK", "1")
    with pytest.raises(ZeroDivisionError):
        cli.main(["solvers"])
