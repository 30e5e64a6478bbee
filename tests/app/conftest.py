"""Runs of ``mesh-grasp`` shared by the tests of graspqp.app (each made once per test session of the package)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from .helpers import run


@pytest.fixture(scope="package")
def towel_roll_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], dict[str, Any], Path]:
    directory = tmp_path_factory.mktemp("towel")
    result = run(
        "refine", "towel_roll", "--trials", "3", "--max-steps", "400", "--seed", "7",
        "--json", "report.json", "--plot", "figure.png", cwd=directory,
    )
    report = json.loads((directory / "report.json").read_text()) if result.returncode == 0 else {}
    return result, report, directory


@pytest.fixture(scope="package")
def ellipsoid_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[subprocess.CompletedProcess[str], dict[str, Any], Path]:
    directory = tmp_path_factory.mktemp("ellipsoid")
    result = run(
        "refine", "ellipsoid:0.03,0.06,0.09", "--finger-radius", "0", "--contacts", "3", "--trials", "2",
        "--law", "exact", "--max-steps", "600", "--json", "report.json", "--plot", "figure.png", cwd=directory,
    )
    report = json.loads((directory / "report.json").read_text()) if result.returncode == 0 else {}
    return result, report, directory


@pytest.fixture(scope="package")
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
