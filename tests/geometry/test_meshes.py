"""Mesh files (load_mesh), their formats and errors, and the bundled meshes."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from graspqp import GraspQPWarning, MeshError, bundled_meshes, load_mesh, repair_mesh

BUNDLED = ("towel_roll", "mustard_bottle", "bleach_cleanser", "cracker_box", "mug")


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply", ".glb"])
def test_load_mesh_formats(tmp_path, suffix):
    box = trimesh.creation.box(extents=[0.1, 0.2, 0.3])
    path = tmp_path / f"box{suffix}"
    box.export(path)
    mesh = load_mesh(path)
    assert isinstance(mesh, trimesh.Trimesh)
    assert len(mesh.faces) == 12 and mesh.is_watertight
    assert mesh.volume == pytest.approx(0.1 * 0.2 * 0.3, rel=1e-6)
    assert mesh.metadata["file_name"] == str(path)


def test_load_mesh_concatenates_scene(tmp_path):
    first = trimesh.creation.box(extents=[0.1, 0.1, 0.1])
    second = trimesh.creation.icosphere(subdivisions=1, radius=0.05)
    second.apply_translation([0.5, 0.0, 0.0])
    path = tmp_path / "scene.glb"
    trimesh.Scene([first, second]).export(path)
    mesh = load_mesh(path)
    assert len(mesh.faces) == len(first.faces) + len(second.faces)
    assert mesh.bounds[1, 0] == pytest.approx(0.55, abs=1e-6)


def test_load_mesh_missing_file(tmp_path):
    path = tmp_path / "nope.stl"
    with pytest.raises(MeshError, match="not found") as raised:
        load_mesh(path)
    assert raised.value.path == str(path)
    assert "towel_roll" in str(raised.value)  # says what is available instead


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("garbage.stl", b"solid x\nthis is not an stl file at all\x00\x01\x02"),
        ("truncated.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 100\n"),
        ("bad.glb", b"glTF\x02\x00\x00\x00garbage"),
    ],
)
def test_load_mesh_unparseable(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshError) as raised:
        load_mesh(path)
    assert str(path) in str(raised.value)
    assert raised.value.path == str(path)


def test_load_mesh_empty(tmp_path):
    for name, content in (("empty.obj", b""), ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n")):
        path = tmp_path / name
        path.write_bytes(content)
        with pytest.raises(MeshError, match="not a triangle mesh|empty|no triangles"):
            load_mesh(path)


def test_load_mesh_unsupported_extension_and_directory(tmp_path):
    path = tmp_path / "mesh.xyz3"
    path.write_text("1 2 3")
    with pytest.raises(MeshError, match="unsupported mesh format"):
        load_mesh(path)
    with pytest.raises(MeshError, match="directory"):
        load_mesh(tmp_path)


def test_load_mesh_warns_about_millimetres(tmp_path):
    path = tmp_path / "big.stl"
    trimesh.creation.box(extents=[100.0, 200.0, 300.0]).export(path)
    with pytest.warns(GraspQPWarning, match="millimetres"):
        load_mesh(path)


def test_bundled_meshes_present():
    meshes = bundled_meshes()
    assert set(BUNDLED) <= set(meshes)
    assert all(isinstance(path, Path) and path.is_file() for path in meshes.values())


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_mesh_is_clean_and_stands_on_table(name):
    mesh = load_mesh(bundled_meshes()[name])
    assert mesh.is_watertight and mesh.is_volume and mesh.volume > 0
    assert mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-7)
    np.testing.assert_allclose(mesh.bounds[0, :2], -mesh.bounds[1, :2], atol=1e-6)  # centred on z
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, report = repair_mesh(mesh)
    assert not report.changed
    assert 0.05 < mesh.extents.max() < 0.3  # metres


def test_towel_roll_dimensions():
    mesh = load_mesh(bundled_meshes()["towel_roll"])
    np.testing.assert_allclose(mesh.extents, [0.10, 0.10, 0.20], atol=1e-7)
    assert len(mesh.faces) == 4 * 64 and mesh.is_convex
