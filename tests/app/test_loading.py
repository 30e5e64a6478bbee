"""OBJECT on the command line: analytic specs, bundled meshes, repaired meshes, the default."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from graspqp.app.exits import EXIT_INPUT, CommandError
from graspqp.app.loading import DEFAULT_OBJECT, default_object, load_object

from .helpers import run_in_process


def test_the_default_object_is_the_towel_roll(tmp_path: Path) -> None:
    code, out, err = run_in_process(["refine", "--trials", "1", "--max-steps", "50", "--json", str(tmp_path / "r.json")])
    assert code == 0, err
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["object"]["argument"] == "towel_roll"
    assert "towel_roll" in out
    assert default_object() == DEFAULT_OBJECT


def test_a_repaired_mesh_warns_on_stderr_and_is_recorded(bad_meshes: Path, tmp_path: Path) -> None:
    argv = ["refine", str(bad_meshes / "holey.stl"), "--trials", "1", "--max-steps", "50", "--json", str(tmp_path / "r.json")]
    code, _, err = run_in_process(argv)
    assert code == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("mesh-grasp: warning:")]
    assert len(warnings) == 1 and "repaired" in warnings[0]
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["object"]["source"] == "mesh" and len(report["object"]["repairs"]) == 1


def test_an_analytic_spec_loads_with_its_report_fields() -> None:
    stream = io.StringIO()
    loaded = load_object("sphere:0.05", 0.01, stream)
    info = loaded.info
    assert (info["argument"], info["source"], info["path"], info["faces"], info["repairs"]) == ("sphere:0.05", "analytic", None, None, [])
    assert info["fingertip_radius"] == 0.01 and info["characteristic_length"] == pytest.approx(0.05)
    assert info["description"] == loaded.surface.describe() and stream.getvalue() == ""
    with pytest.raises(CommandError, match="unknown object spec kind 'blob'") as raised:
        load_object("blob:1", 0.01, stream)
    assert raised.value.code == EXIT_INPUT
