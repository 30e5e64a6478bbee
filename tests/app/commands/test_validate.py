"""``mesh-grasp validate`` and ``refine --validate``: one code path, the report and its schema,
and the clear errors (another schema, NaN, a missing mesh, no MuJoCo, an old gripper report)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pytest

from graspqp.app.exits import EXIT_INPUT, EXIT_OK, EXIT_USAGE
from graspqp.app.report import validate_report

from ..helpers import leftovers, run_in_process

pytest.importorskip("mujoco", reason="the physics extra is not installed (pip install graspqp[physics])")

#: Two fast trials on an analytic sphere.
REFINE = ["refine", "sphere:0.05", "--trials", "2", "--max-steps", "300"]


def _without_timings(record: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in record.items() if key != "time"}


@pytest.fixture(scope="module")
def refined(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any], str]:
    """``refine --validate --json`` on the sphere: (report path, report, stdout)."""
    path = tmp_path_factory.mktemp("validate") / "refined.json"
    code, out, err = run_in_process([*REFINE, "--validate", "--json", str(path)])
    assert code == EXIT_OK, err
    return path, json.loads(path.read_text()), out


def _edited(refined: tuple[Path, dict[str, Any], str], tmp_path: Path, **changes: Any) -> Path:
    """A copy of the refined report with top-level fields replaced."""
    path = tmp_path / "edited.json"
    path.write_text(json.dumps({**refined[1], **changes}))
    return path


def test_refine_validate_adds_the_holds_column_and_the_records(refined) -> None:
    _, report, out = refined
    validate_report(report)
    header = next(line for line in out.splitlines() if line.startswith("trial"))
    assert "holds" in header and "physics (graspqp protocol v1): held" in out
    for trial in report["trials"]:
        validation = trial["validation"]
        assert validation["status"] in ("held", "slipped", "settle", "penetration")
        assert validation["success"] == (validation["status"] == "held")
        assert [d["name"] for d in validation["disturbances"]] == report["validation"]["settings"]["disturbances"]
        assert validation["success_probability"] is None and validation["hand_bodies"] == 0
        assert trial["final_configuration"] is None  # free contacts
    summary = report["validation"]["summary"]
    assert summary["validated"] == 2 and summary["held"] == sum(t["validation"]["success"] for t in report["trials"])
    assert summary["held"] == 2  # converged antipodal grasps on a sphere hold


def test_validate_a_refine_report_end_to_end(refined, tmp_path: Path) -> None:
    path, source, _ = refined
    out_path = tmp_path / "validated.json"
    code, out, err = run_in_process(["validate", str(path), "--out", str(out_path)])
    assert code == EXIT_OK, err
    report = json.loads(out_path.read_text())
    validate_report(report)
    assert report["command"] == "validate" and report["source"]["path"] == str(path)
    assert report["object"] == source["object"] and report["refine_settings"] == source["settings"]
    # One code path: the verdicts are those refine --validate wrote, timings aside.
    for trial, original in zip(report["trials"], source["trials"]):
        assert trial["index"] == original["index"] and trial["converged"] == original["converged"]
        assert _without_timings(trial["validation"]) == _without_timings(original["validation"])
    summary = report["validation"]["summary"]
    assert (summary["validated"], summary["held"], summary["hold_rate"]) == (2, 2, 1.0)
    assert summary["hold_rate_converged"] == 1.0 and summary["hold_rate_force_closure"] == 1.0
    assert "wrote report" in out and leftovers(tmp_path) == ["validated.json"]


def test_validate_with_pose_noise_and_a_trial_subset(refined, tmp_path: Path) -> None:
    out_path = tmp_path / "noisy.json"
    argv = ["validate", str(refined[0]), "--trials", "1", "--preset", "dexgraspbench", "--mass", "0.3",
            "--noise-samples", "2", "--noise-mm", "1", "--noise-deg", "1", "--seed", "4", "--out", str(out_path), "-q"]
    code, out, err = run_in_process(argv)
    assert code == EXIT_OK, err
    assert len(out.strip().splitlines()) == 1 and "dexgraspbench" in out  # --quiet: the summary line only
    report = json.loads(out_path.read_text())
    validate_report(report)
    settings = report["validation"]["settings"]
    assert settings["trials"] == [1] and settings["preset"] == "dexgraspbench" and settings["mass"] == 0.3
    assert settings["noise"] == {"samples": 2, "translation": 0.001, "rotation": 1.0, "seed": 4}
    (trial,) = report["trials"]
    robustness = trial["validation"]["robustness"]
    assert len(robustness["successes"]) == 2
    assert trial["validation"]["success_probability"] == robustness["success_probability"]
    assert report["validation"]["summary"]["mean_success_probability"] == robustness["success_probability"]


@pytest.mark.parametrize(
    "changes, fragment",
    [
        ({"command": "check"}, "is a mesh-grasp 'check' report"),
        ({"schema_version": 99}, "schema_version 99"),
        ({"summary": {}}, "does not match the refine report schema"),
    ],
    ids=["another command", "another schema version", "broken schema"],
)
def test_a_report_of_another_schema_is_refused(refined, tmp_path: Path, changes: dict[str, Any], fragment: str) -> None:
    code, _, err = run_in_process(["validate", str(_edited(refined, tmp_path, **changes)), "--out", str(tmp_path / "o.json")])
    assert code == EXIT_INPUT and fragment in err
    assert leftovers(tmp_path) == ["edited.json"]


def test_nan_in_a_report_is_refused(refined, tmp_path: Path) -> None:
    path = tmp_path / "nan.json"
    report = refined[1]
    trials = [dict(trial, final=dict(trial["final"], points=[[float("nan"), 0.0, 0.0], *trial["final"]["points"][1:]]))
              for trial in report["trials"]]
    path.write_text(json.dumps({**report, "trials": trials}))  # json writes NaN, which strict JSON has not
    code, _, err = run_in_process(["validate", str(path)])
    assert code == EXIT_INPUT and "NaN" in err


def test_a_missing_mesh_is_refused(refined, tmp_path: Path) -> None:
    obj = {**refined[1]["object"], "source": "mesh", "argument": "gone.stl", "path": "gone.stl", "faces": 80}
    code, _, err = run_in_process(["validate", str(_edited(refined, tmp_path, object=obj))])
    assert code == EXIT_INPUT and "mesh gone.stl is missing" in err


def test_a_gripper_report_without_final_configurations_is_refused(refined, tmp_path: Path) -> None:
    trials = [{key: value for key, value in trial.items() if key != "final_configuration"} for trial in refined[1]["trials"]]
    path = _edited(refined, tmp_path, settings={**refined[1]["settings"], "hand": "gripper"}, trials=trials)
    code, _, err = run_in_process(["validate", str(path)])
    assert code == EXIT_INPUT and "no final_configuration" in err


def test_trials_out_of_range_and_repeated_are_refused(refined) -> None:
    code, _, err = run_in_process(["validate", str(refined[0]), "--trials", "5"])
    assert code == EXIT_INPUT and "--trials 5 is not in" in err
    code, _, err = run_in_process(["validate", str(refined[0]), "--trials", "1,1"])
    assert code == EXIT_USAGE and "twice" in err


def test_without_mujoco_the_commands_name_the_physics_extra(refined, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` fail
    for argv in (["validate", str(refined[0]), "--out", str(tmp_path / "v.json")],
                 [*REFINE, "--validate", "--json", str(tmp_path / "r.json")],
                 ["dataset", "sphere:0.05", "--out", str(tmp_path / "data"), "--validate", "--workers", "0"]):
        code, out, err = run_in_process(argv)
        assert code == EXIT_USAGE, (argv, err)
        assert "pip install graspqp[physics]" in err and err.startswith("mesh-grasp: error:")
        assert out == ""  # stopped before any work: refine did not refine
    assert leftovers(tmp_path) == []


def test_a_gripper_trial_is_validated_with_its_palm_and_links(tmp_path: Path) -> None:
    refined = tmp_path / "gripper.json"
    argv = ["refine", "sphere:0.03", "--hand", "gripper", "--trials", "1", "--max-steps", "300", "--validate",
            "--json", str(refined), "-q"]
    code, _, err = run_in_process(argv)
    assert code == EXIT_OK, err
    (trial,) = json.loads(refined.read_text())["trials"]
    assert len(trial["final_configuration"]) == 7 and trial["validation"]["hand_bodies"] == 3  # palm, two links
    code, _, err = run_in_process(["validate", str(refined), "--out", str(tmp_path / "v.json"), "-q"])
    assert code == EXIT_OK, err
    (again,) = json.loads((tmp_path / "v.json").read_text())["trials"]
    assert _without_timings(again["validation"]) == _without_timings(trial["validation"])
