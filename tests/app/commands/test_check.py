"""``mesh-grasp check``: closure and ε of given contacts, and of a refine report's best trial."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from graspqp.app.commands.check import given_points, parse_point
from graspqp.app.exits import EXIT_INPUT, EXIT_USAGE, CommandError
from graspqp.app.report import validate_report

from ..helpers import assert_valid_png, run, run_in_process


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


def test_a_far_point_is_projected_with_a_warning() -> None:
    code, out, err = run_in_process(["check", "sphere:0.05", "--points", "0.3,0,0", "-0.06,0,0", "--quiet"])
    assert code == 0, err
    assert err.startswith("mesh-grasp: warning: point 0 is ") and "projected onto the object" in err
    assert out.startswith("force closure (soft, mu=0.5, 8 edges): ")


def test_points_are_parsed_and_checked_before_anything_is_loaded(tmp_path: Path) -> None:
    assert parse_point("0.1;0,-2", 0) == [0.1, 0.0, -2.0]
    with pytest.raises(CommandError, match="point 1 'a,b,c' is not three numbers") as raised:
        parse_point("a,b,c", 1)
    assert raised.value.code == EXIT_INPUT
    file = tmp_path / "points.json"
    file.write_text(json.dumps({"points": [[1, 0, 0], [-1, 0, 0]]}))
    from argparse import Namespace

    points = given_points(Namespace(points=None, points_json=file, trial=None))
    assert points.shape == (2, 3) and points.dtype == np.float64
    with pytest.raises(CommandError) as both:
        given_points(Namespace(points=["1,0,0", "-1,0,0"], points_json=file, trial=None))
    assert both.value.code == EXIT_USAGE
