"""``--hand barrett|MODEL`` and ``mesh-grasp hand check``: models listed and tried on a sphere, clear errors."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("mujoco")

from graspqp.app.exits import EXIT_INPUT, EXIT_OK, EXIT_USAGE
from graspqp.app.report import validate_report
from tests.hands import small_hand

from ..helpers import run_in_process


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return small_hand.write(tmp_path_factory.mktemp("cli_hand"))


def test_hand_check_lists_the_model_and_reaches_an_equilibrium(files):
    code, out, err = run_in_process(["hand", "check", str(files[0]), "--fingertips", "tip1,tip2",
                                     "--fingertip-radius", "0.008", "--trials", "1", "--max-steps", "300"])
    assert code == EXIT_OK, err
    for text in ("j1b", "j1b = 0.1 + 0.5·j1a", "[-0.2, 1]", "set by j1b / j1a", "fingertip_tip1", "palm box",
                 "sphere test", "OK: 1 of 1"):
        assert text in out, text


def test_hand_check_warns_loudly_about_what_it_cannot_model(files, tmp_path):
    path = tmp_path / "nonlinear.xml"
    path.write_text(files[1].read_text().replace('polycoef="0.1 0.5 0 0 0"/>\n    <joint joint1="j2b"',
                                                 'polycoef="0.1 0.5 0.3 0 0"/>\n    <joint joint1="j2b"'))
    code, out, err = run_in_process(["hand", "check", str(path), "--fingertips", "site1,site2", "--trials", "1",
                                     "--max-steps", "50"])
    assert "WARNING" in err and "NOT MODELLED" in out and "nonlinear" in out
    assert code in (EXIT_OK, EXIT_INPUT)


def test_a_fingertip_that_cannot_reach_is_reported_not_crashed(files, tmp_path):
    # Both fingertips on the palm: no joint moves them apart, so they cannot both touch a sphere.
    path = tmp_path / "stuck.xml"
    path.write_text(files[1].read_text().replace(
        '<geom type="box" size="0.04 0.02 0.01" mass="0.2"/>',
        '<geom type="box" size="0.04 0.02 0.01" mass="0.2"/><site name="nub1" pos="-0.01 0 0.02" size="0.005"/>'
        '<site name="nub2" pos="0.01 0 0.02" size="0.005"/>'))
    code, out, err = run_in_process(["hand", "check", str(path), "--fingertips", "nub1,nub2", "--trials", "1",
                                     "--max-steps", "30"])
    assert code == EXIT_INPUT, err
    assert "FAILED" in out and "Traceback" not in err
    assert [line for line in err.splitlines() if line.strip()] == [line for line in err.splitlines() if "error:" in line]
    assert "reached no equilibrium grasp" in err


@pytest.mark.parametrize("argv, message", [
    (["hand", "check", "missing.urdf", "--fingertips", "a,b"], "no such file"),
    (["hand", "check", "{urdf}", "--fingertips", "tip1,nail", "--fingertip-radius", "0.01"], "unknown fingertip 'nail'"),
    (["refine", "sphere:0.03", "--hand", "{mjcf}", "--fingertips", "site1", "--contacts", "2"], "needs 2 fingertips"),
    (["refine", "sphere:0.03", "--hand", "{mjcf}"], "needs --fingertips"),
    (["refine", "sphere:0.03", "--hand", "robot.sdf"], "unknown --hand"),
    (["refine", "sphere:0.03", "--hand", "barrett", "--fingertips", "a,b"], "go with --hand MODEL"),
    (["refine", "sphere:0.05", "--hand", "gripper", "--contacts", "3"], "two fingers"),
    (["hand", "check", "{broken}", "--fingertips", "a,b"], "does not load"),
])
def test_bad_hands_exit_2_with_one_line(files, tmp_path, argv, message):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body></worldbody></mujoco>")
    argv = [a.format(urdf=files[0], mjcf=files[1], broken=broken) for a in argv]
    code, out, err = run_in_process(argv)
    assert code == EXIT_USAGE
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], err


def test_refine_with_a_model_hand_writes_a_valid_report(files, tmp_path):
    report_path = tmp_path / "report.json"
    code, out, err = run_in_process(["refine", "sphere:0.02", "--hand", str(files[1]), "--fingertips", "site1,site2",
                                     "--trials", "1", "--max-steps", "300", "--no-table", "--json", str(report_path),
                                     "-q"])
    assert code == EXIT_OK, err
    report = json.loads(report_path.read_text())
    validate_report(report)
    assert report["settings"]["hand"] == str(files[1]) and report["settings"]["contacts"] == 2
    assert report["object"]["fingertip_radius"] == pytest.approx(0.008)
    assert report["trials"][0]["converged"]
