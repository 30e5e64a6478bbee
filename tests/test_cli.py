"""The ``mesh-grasp`` command end to end: exit codes, the JSON report and its schema, the figures,
every error case (its exit code, one-line message, and no partial output), atomic writes."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from graspqp import cli
from graspqp.errors import NoSolutionFound
from graspqp.report import SCHEMA_VERSION, SchemaError, dump_report, schema_markdown, validate_report

REPO = Path(__file__).resolve().parent.parent
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run_in_process(argv: list[str]) -> tuple[int, str, str]:
    """cli.main in this process (argparse's own messages captured too): (code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "graspqp.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def assert_valid_png(path: Path) -> None:
    from matplotlib.image import imread

    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 300 and image.shape[2] in (3, 4)
    assert float(np.std(image[..., :3])) > 0.02  # not a blank canvas


def leftovers(directory: Path) -> list[str]:
    """Files a failed run must not leave behind: outputs and temporary files."""
    return sorted(p.name for p in directory.iterdir() if p.suffix in (".json", ".png", ".tmp") or p.name.startswith("."))


# --------------------------------------------------------------------------- refine, end to end


@pytest.fixture(scope="module")
def towel_roll_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], dict[str, Any], Path]:
    directory = tmp_path_factory.mktemp("towel")
    result = run(
        "refine", "towel_roll", "--trials", "3", "--max-steps", "400", "--seed", "7",
        "--json", "report.json", "--plot", "figure.png", cwd=directory,
    )
    report = json.loads((directory / "report.json").read_text()) if result.returncode == 0 else {}
    return result, report, directory


@pytest.fixture(scope="module")
def ellipsoid_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], dict[str, Any], Path]:
    directory = tmp_path_factory.mktemp("ellipsoid")
    result = run(
        "refine", "ellipsoid:0.03,0.06,0.09", "--finger-radius", "0", "--contacts", "3", "--trials", "2",
        "--law", "exact", "--max-steps", "600", "--json", "report.json", "--plot", "figure.png", cwd=directory,
    )
    report = json.loads((directory / "report.json").read_text()) if result.returncode == 0 else {}
    return result, report, directory


@pytest.mark.parametrize("fixture", ["towel_roll_run", "ellipsoid_run"])
def test_refine_exits_0_and_writes_a_report_matching_its_schema(fixture: str, request: pytest.FixtureRequest) -> None:
    result, report, _ = request.getfixturevalue(fixture)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    validate_report(report)
    assert report["schema_version"] == SCHEMA_VERSION and report["command"] == "refine"
    settings = report["settings"]
    assert len(report["trials"]) == settings["trials"]
    for trial in report["trials"]:
        k = settings["contacts"]
        for stage in ("initial", "final"):
            grasp = trial[stage]
            for key in ("points", "contacts", "normals"):
                assert np.asarray(grasp[key]).shape == (k, 3)
            assert np.allclose(np.linalg.norm(grasp["normals"], axis=1), 1.0, atol=1e-9)
            assert isinstance(grasp["closure"]["is_force_closure"], bool)
            assert grasp["quality"]["epsilon"] >= 0.0
            # The physical contacts sit rho inside the fingertip centres, along the normal.
            rho = report["object"]["fingertip_radius"]
            offset = np.asarray(grasp["points"]) - np.asarray(grasp["contacts"])
            assert np.allclose(offset, rho * np.asarray(grasp["normals"]), atol=1e-9)
        history = trial["history"]
        assert len(history["force_error"]) == len(history["moment_error"]) == trial["steps"] + 1
        assert history["force_error"][-1] == pytest.approx(trial["final"]["force_error"])
        assert history["moment_error"][0] == pytest.approx(trial["initial"]["moment_error"])
        assert trial["converged"] == (trial["status"] == "converged")
        if trial["converged"]:
            assert trial["final"]["force_error"] <= settings["tol"] and trial["final"]["moment_error"] <= settings["tol"]
        else:
            assert trial["steps"] == settings["max_steps"]
        assert trial["limits"] is None and trial["solver"] is None  # free contacts
    summary = report["summary"]
    trials = report["trials"]
    assert summary["converged"] == sum(t["converged"] for t in trials)
    assert summary["force_closure"] == sum(t["final"]["closure"]["is_force_closure"] for t in trials)
    if summary["best_trial"] is not None:
        best = trials[summary["best_trial"]]["final"]["quality"]["epsilon"]
        assert best == max(t["final"]["quality"]["epsilon"] for t in trials if t["final"]["closure"]["is_force_closure"])


def test_refine_on_a_bundled_mesh_records_where_it_came_from(towel_roll_run) -> None:
    _, report, _ = towel_roll_run
    source = report["object"]
    assert source["source"] == "bundled" and source["path"].endswith("towel_roll.stl") and source["faces"] > 0
    assert report["argv"][:2] == ["refine", "towel_roll"]
    # The seed decides the starts: the report's first start is surface.sample(trials * k, rng=seed)[0].
    from graspqp.objects import load_surface

    surface = load_surface("towel_roll", 0.01)
    starts = surface.sample(3 * 2, rng=7).reshape(3, 2, 3)
    first = surface.project(starts[0])
    assert np.allclose(report["trials"][0]["initial"]["points"], first, atol=1e-9)


def test_refine_on_point_contacts_of_an_ellipsoid_converges(ellipsoid_run) -> None:
    _, report, _ = ellipsoid_run
    assert report["object"]["source"] == "analytic" and report["object"]["path"] is None
    assert report["object"]["characteristic_length"] == pytest.approx(0.09)
    assert report["summary"]["converged"] == 2
    assert report["summary"]["force_closure"] == 2  # unit frictionless equilibrium is force closure


@pytest.mark.parametrize("fixture", ["towel_roll_run", "ellipsoid_run"])
def test_refine_writes_a_valid_png(fixture: str, request: pytest.FixtureRequest) -> None:
    _, _, directory = request.getfixturevalue(fixture)
    assert_valid_png(directory / "figure.png")
    assert sorted(p.name for p in directory.iterdir()) == ["figure.png", "report.json"]  # no temporary files left


def test_refine_with_the_gripper_reports_limits_and_solver_statistics(tmp_path: Path) -> None:
    result = run(
        "refine", "towel_roll", "--hand", "gripper", "--trials", "2", "--max-steps", "300", "--solver", "daqp",
        "--json", "report.json", "--plot", "figure.png", cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    validate_report(report)
    assert report["settings"]["hand"] == "gripper" and report["settings"]["solver"] == "daqp"
    from graspqp.hands import TwoFingerGripper

    low, high = TwoFingerGripper(fingertip_radius=0.01).aperture_range
    for trial in report["trials"]:
        width = np.linalg.norm(np.subtract(*trial["initial"]["points"]))
        assert low <= width <= high  # starts are drawn within the gripper's aperture range
        assert trial["solver"]["solves"] == trial["steps"] and trial["solver"]["name"] == "daqp"
        limits = trial["limits"]
        assert isinstance(limits["binding"], list) and isinstance(limits["binding_steps"], dict)
        assert len(limits["fingertip_distance"]) == 2
        if trial["converged"]:  # converged with a hand means the fingertips touch the object
            assert max(abs(d) for d in limits["fingertip_distance"]) <= trial["details"]["contact_tolerance"]
    assert "binding limits" in result.stdout
    assert_valid_png(tmp_path / "figure.png")


def test_refine_prints_one_row_per_trial_and_a_summary_without_a_progress_bar_off_a_terminal(towel_roll_run) -> None:
    result, report, _ = towel_roll_run
    lines = result.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if line.lstrip().startswith("trial"))
    rows = lines[header + 1 : header + 1 + len(report["trials"])]
    for trial, row in zip(report["trials"], rows):
        fields = row.split()
        assert int(fields[0]) == trial["index"] and int(fields[2]) == trial["steps"]
        assert fields[1] == ("yes" if trial["converged"] else "no")
    summary = report["summary"]
    assert any(line.startswith(f"{summary['converged']}/3 converged") for line in lines)
    assert "\r" not in result.stderr  # stderr is a pipe here: no progress bar


def test_quiet_prints_only_the_summary() -> None:
    code, out, err = run_in_process(["refine", "sphere:0.05", "--trials", "2", "--max-steps", "200", "--quiet"])
    assert code == 0, err
    assert len(out.splitlines()) == 1 and "converged" in out
    assert err == ""


def test_the_default_object_is_the_towel_roll(tmp_path: Path) -> None:
    code, out, err = run_in_process(["refine", "--trials", "1", "--max-steps", "50", "--json", str(tmp_path / "r.json")])
    assert code == 0, err
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["object"]["argument"] == "towel_roll"
    assert "towel_roll" in out


# --------------------------------------------------------------------------- check and solvers


def test_check_reports_closure_of_given_contacts(tmp_path: Path) -> None:
    soft = run(
        "check", "sphere:0.05", "--points", "0.06,0,0", "-0.06,0,0", "--json", "soft.json", "--plot", "soft.png", cwd=tmp_path
    )
    assert soft.returncode == 0, soft.stderr
    report = json.loads((tmp_path / "soft.json").read_text())
    validate_report(report)
    assert report["command"] == "check"
    grasp = report["grasp"]
    assert np.allclose(grasp["contacts"], [[0.05, 0, 0], [-0.05, 0, 0]], atol=1e-12)
    assert np.allclose(report["distance"], [0.0, 0.0], atol=1e-12)  # given points were fingertip centres
    assert grasp["closure"]["is_force_closure"] and grasp["closure"]["rank"] == 6
    assert grasp["quality"]["epsilon"] > 0
    assert "force closure (soft, mu=0.5, 8 edges): yes" in soft.stdout
    assert_valid_png(tmp_path / "soft.png")
    # Two hard point contacts are never force closure in 3-D: rank 5.
    code, out, err = run_in_process(["check", "sphere:0.05", "--points", "0.06,0,0", "-0.06,0,0", "--contact", "hard", "--quiet"])
    assert code == 0, err
    assert ": no (rank_deficient, rank 5" in out


def test_check_takes_the_contacts_of_a_refine_report(towel_roll_run) -> None:
    _, report, directory = towel_roll_run
    code, _, err = run_in_process(
        ["check", "towel_roll", "--points-json", str(directory / "report.json"), "--json", str(directory / "check.json")]
    )
    try:
        assert code == 0, err
        checked = json.loads((directory / "check.json").read_text())
        trial = report["summary"]["best_trial"] if report["summary"]["best_trial"] is not None else 0
        final = report["trials"][trial]["final"]
        assert np.allclose(checked["grasp"]["contacts"], final["contacts"], atol=1e-9)
        assert checked["grasp"]["closure"]["is_force_closure"] == final["closure"]["is_force_closure"]
        assert checked["grasp"]["quality"]["epsilon"] == pytest.approx(final["quality"]["epsilon"], abs=1e-9)
    finally:
        (directory / "check.json").unlink(missing_ok=True)


def test_solvers_lists_the_installed_backends_and_defaults(tmp_path: Path) -> None:
    result = run("solvers", "--json", "solvers.json", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "solvers.json").read_text())
    validate_report(report)
    from graspqp.closure import closure_backends
    from graspqp.solvers import available_solvers, default_solver

    assert report["qp"]["installed"] == list(available_solvers()) and report["qp"]["default"] == default_solver()
    assert report["lp"]["installed"] == list(closure_backends()) and report["lp"]["default"] in report["lp"]["installed"]
    assert f"{default_solver():<22} default" in result.stdout


# --------------------------------------------------------------------------- errors


@pytest.fixture(scope="module")
def bad_meshes(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import trimesh

    directory = tmp_path_factory.mktemp("meshes")
    (directory / "garbage.stl").write_text("this is not a mesh\n")
    (directory / "empty.stl").write_bytes(b"")
    box = trimesh.creation.box(extents=[0.08, 0.06, 0.1])
    trimesh.Trimesh(box.vertices, box.faces[:-1], process=False).export(directory / "holey.stl")
    cylinder = trimesh.creation.cylinder(radius=0.04, height=0.1, sections=64)
    side = np.abs(cylinder.face_normals[:, 2]) < 0.5
    trimesh.Trimesh(cylinder.vertices, cylinder.faces[side], process=False).export(directory / "tube.stl")
    return directory


# (name, arguments, exit code, a fragment of the message)
ERROR_CASES = [
    ("missing file", ["refine", "{meshes}/nothing_here.stl"], cli.EXIT_INPUT, "not found"),
    ("unreadable mesh", ["refine", "{meshes}/garbage.stl"], cli.EXIT_INPUT, "garbage.stl"),
    ("empty mesh", ["refine", "{meshes}/empty.stl"], cli.EXIT_INPUT, "empty.stl"),
    ("unrepairable mesh", ["refine", "{meshes}/tube.stl"], cli.EXIT_INPUT, "not watertight"),
    ("bad spec numbers", ["refine", "sphere:abc"], cli.EXIT_INPUT, "must be numbers"),
    ("bad spec kind", ["refine", "blob:1,2"], cli.EXIT_INPUT, "unknown object spec kind 'blob'"),
    ("negative size", ["refine", "cylinder:0.05,-1"], cli.EXIT_INPUT, "> 0"),
    ("NaN in --points", ["check", "sphere:0.05", "--points", "nan,0,0", "0,0,0.06"], cli.EXIT_INPUT, "NaN"),
    ("one point", ["check", "sphere:0.05", "--points", "0.06,0,0"], cli.EXIT_INPUT, "at least two contacts"),
    ("short point", ["check", "sphere:0.05", "--points", "0.06,0", "0,0,1"], cli.EXIT_INPUT, "x,y,z"),
    ("no points", ["check", "sphere:0.05"], cli.EXIT_USAGE, "exactly one of --points"),
    ("3 contacts on the gripper", ["refine", "sphere:0.05", "--hand", "gripper", "--contacts", "3"], cli.EXIT_USAGE, "two fingers"),
    ("gripper fingertips too thin", ["refine", "sphere:0.05", "--hand", "gripper", "--finger-radius", "0.005"], cli.EXIT_USAGE, "link_thickness"),
    ("object too large for the gripper", ["refine", "sphere:1", "--hand", "gripper"], cli.EXIT_INPUT, "aperture range"),
    ("unknown solver", ["refine", "sphere:0.05", "--solver", "nope"], cli.EXIT_USAGE, "unknown --solver 'nope'"),
    ("zero trials", ["refine", "sphere:0.05", "--trials", "0"], cli.EXIT_USAGE, "--trials"),
    ("NaN tolerance", ["refine", "sphere:0.05", "--tol", "nan"], cli.EXIT_USAGE, "--tol"),
    ("unknown law", ["refine", "sphere:0.05", "--law", "fast"], cli.EXIT_USAGE, "invalid choice: 'fast'"),
    ("box with point contacts", ["refine", "box:0.1,0.1,0.1", "--finger-radius", "0"], cli.EXIT_INPUT, "rounded fingertip"),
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
        command = [sys.executable, "-m", "graspqp.cli", *_error_argv(arguments, bad_meshes, directory)]
        process = subprocess.Popen(command, cwd=directory, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        processes.append((name, code, fragment, directory, process))
    for name, code, fragment, directory, process in processes:  # run concurrently, checked in turn
        stdout, stderr = process.communicate(timeout=120)
        assert process.returncode == code, (name, stdout, stderr)
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and fragment in lines[0] and "Traceback" not in stderr, (name, stderr)
        assert leftovers(directory) == [], name


def test_a_repaired_mesh_warns_on_stderr_and_is_recorded(bad_meshes: Path, tmp_path: Path) -> None:
    argv = ["refine", str(bad_meshes / "holey.stl"), "--trials", "1", "--max-steps", "50", "--json", str(tmp_path / "r.json")]
    code, _, err = run_in_process(argv)
    assert code == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("mesh-grasp: warning:")]
    assert len(warnings) == 1 and "repaired" in warnings[0]
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["object"]["source"] == "mesh" and len(report["object"]["repairs"]) == 1


def test_an_unwritable_output_is_refused_before_the_run(tmp_path: Path) -> None:
    code, _, err = run_in_process(["refine", "sphere:0.05", "--json", str(tmp_path / "missing" / "r.json")])
    assert code == cli.EXIT_OUTPUT
    assert "does not exist" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "missing").exists()


def test_help_lists_every_exit_code() -> None:
    result = subprocess.run([sys.executable, "-m", "graspqp.cli", "refine", "--help"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0
    for code, meaning in cli.EXIT_CODES.items():
        assert f"{code:>3}  {meaning}" in result.stdout


# --------------------------------------------------------------------------- in process: failures mid-run




def test_a_solver_failure_exits_4_and_leaves_the_previous_report_untouched(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    refine_module = importlib.import_module("graspqp.refinement")  # graspqp.refine is the function
    report = tmp_path / "r.json"
    report.write_text("previous report\n")

    def failing(*args: Any, **kwargs: Any) -> Any:
        raise NoSolutionFound("no closure LP backend gave an answer passing the re-check")

    monkeypatch.setattr(refine_module, "refine_batch", failing)
    code, out, err = run_in_process(["refine", "sphere:0.05", "--trials", "2", "--json", str(report), "--plot", str(tmp_path / "f.png")])
    assert code == cli.EXIT_SOLVER
    assert err.strip() == "mesh-grasp: error: solver failure: no closure LP backend gave an answer passing the re-check"
    assert report.read_text() == "previous report\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_a_hand_step_no_solver_solves_stops_that_trial_and_exits_4_with_a_complete_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import graspqp.step.solve

    original = graspqp.step.solve.solve_step
    calls = {"count": 0}

    def failing_after_ten(*args: Any, **kwargs: Any) -> Any:
        calls["count"] += 1
        if calls["count"] > 10:
            raise NoSolutionFound("every backend's answer failed the re-check")
        return original(*args, **kwargs)

    monkeypatch.setattr(graspqp.step.solve, "solve_step", failing_after_ten)
    report_path = tmp_path / "r.json"
    code, out, err = run_in_process(
        ["refine", "sphere:0.05", "--hand", "gripper", "--trials", "1", "--max-steps", "200", "--json", str(report_path)]
    )
    assert code == cli.EXIT_SOLVER
    assert err.strip().splitlines() == [
        "mesh-grasp: error: solver failure: trial 0 stopped: every backend's answer failed the re-check"
    ]
    report = json.loads(report_path.read_text())
    validate_report(report)
    trial = report["trials"][0]
    assert trial["status"] == "solver_failed" and not trial["converged"] and trial["steps"] == 10
    assert len(trial["history"]["force_error"]) == 11


@pytest.mark.parametrize(
    "failure, code",
    [(OSError("disk full"), cli.EXIT_OUTPUT), (RuntimeError("boom"), cli.EXIT_INTERNAL)],
    ids=["write error", "bug while drawing"],
)
def test_a_failure_while_writing_leaves_no_partial_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: Exception, code: int) -> None:
    import graspqp.plots

    def half_written(path: Path, *args: Any, **kwargs: Any) -> None:
        Path(path).write_bytes(PNG_SIGNATURE)  # a partial image, then the failure
        raise failure

    monkeypatch.setattr(graspqp.plots, "plot_refinement", half_written)
    code_seen, _, err = run_in_process(
        ["refine", "sphere:0.05", "--trials", "1", "--max-steps", "20", "--json", str(tmp_path / "r.json"), "--plot", str(tmp_path / "f.png")]
    )
    assert code_seen == code
    assert len(err.strip().splitlines()) == 1 and str(failure) in err
    assert list(tmp_path.iterdir()) == []


def test_cli_start_imports_no_plotting_or_heavy_solver_package() -> None:
    probe = "import sys, graspqp.cli; print(sorted(m for m in ('matplotlib', 'cvxpy', 'qpsolvers') if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[]"


# --------------------------------------------------------------------------- pieces


def test_progress_bar_draws_only_when_enabled() -> None:
    stream = io.StringIO()
    bar = cli.Progress(3, stream, enabled=True)
    bar.advance(2)
    assert "\r[" in stream.getvalue() and "2/3 trials" in stream.getvalue()
    bar.close()
    silent = io.StringIO()
    quiet = cli.Progress(3, silent, enabled=False)
    quiet.advance(3)
    quiet.close()
    assert silent.getvalue() == ""


def test_negative_coordinates_after_points_are_values_not_options() -> None:
    argv = ["check", "sphere:1", "--points", "1,0,0", "-1,0,0", "--mu", "0.3"]
    assert cli._attach_point_values(argv) == ["check", "sphere:1", "--points=1,0,0", "--points=-1,0,0", "--mu", "0.3"]
    args = cli.build_parser().parse_args(cli._attach_point_values(argv))
    assert args.points == ["1,0,0", "-1,0,0"] and args.mu == 0.3


def test_validator_rejects_missing_fields_wrong_types_and_versions(ellipsoid_run) -> None:
    _, report, _ = ellipsoid_run
    broken = json.loads(dump_report(report))
    del broken["trials"][0]["final"]["closure"]["rank"]
    with pytest.raises(SchemaError, match=r"\$\.trials\[0\]\.final\.closure: missing required field 'rank'"):
        validate_report(broken)
    wrong = json.loads(dump_report(report))
    wrong["summary"]["converged"] = "2"
    with pytest.raises(SchemaError, match=r"\$\.summary\.converged: expected integer"):
        validate_report(wrong)
    future = dict(report, schema_version=SCHEMA_VERSION + 1)
    with pytest.raises(SchemaError, match="schema_version"):
        validate_report(future)


def test_reports_are_strict_json_without_nan() -> None:
    text = dump_report({"margin": float("-inf"), "values": np.array([1.0, np.nan]), "flag": np.bool_(True)})
    assert json.loads(text) == {"margin": None, "values": [1.0, None], "flag": True}


def test_the_schema_document_is_generated_from_the_schema() -> None:
    document = REPO / "docs" / "json_schema.md"
    assert document.read_text(encoding="utf-8") == schema_markdown(), (
        "docs/json_schema.md is stale: run python -m graspqp.report > docs/json_schema.md"
    )
