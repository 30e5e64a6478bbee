"""Convex decomposition: convex meshes pass through, others are split by CoACD and cached on disk."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh

from graspqp import physics
from graspqp.errors import InvalidInputError

from .cases import waisted_mesh


def test_convex_meshes_are_their_own_part_and_never_means_the_hull() -> None:
    box = physics.PhysicsObject.from_mesh(trimesh.creation.box([0.02, 0.04, 0.06]))
    parts = physics.convex_parts(box)
    assert parts.method == "convex" and len(parts) == 1 and parts.key == ""
    waisted = physics.PhysicsObject.from_mesh(waisted_mesh())
    hull = physics.convex_parts(waisted, physics.DecompositionSettings(mode="never"))
    assert hull.method == "hull" and len(hull) == 1
    assert trimesh.Trimesh(hull.vertices[0], hull.faces[0]).volume == pytest.approx(waisted.mesh.convex_hull.volume)
    with pytest.raises(InvalidInputError, match="mesh object"):
        physics.convex_parts(physics.PhysicsObject.sphere(0.05))


def test_the_decomposition_is_cached_by_content_and_parameters(waisted_parts, decomposition) -> None:
    obj, parts = waisted_parts
    same_mesh = physics.PhysicsObject.from_mesh(obj.mesh.copy())
    assert physics.convex_parts(same_mesh, decomposition) is physics.convex_parts(obj, decomposition)  # in memory
    physics.decompose._MEMORY.clear()
    again = physics.convex_parts(obj, decomposition)
    assert again.cached and again.key == parts.key and again.seconds == 0.0
    for first, second in zip(parts.vertices, again.vertices):
        np.testing.assert_array_equal(first, second)
    path = physics.cache_directory(decomposition) / "coacd" / f"{parts.key}.npz"
    assert path.is_file()
    other = replace(decomposition, threshold=0.2)
    assert physics.decompose._cache_key(obj, other.coacd_parameters(), "x") != physics.decompose._cache_key(
        obj, decomposition.coacd_parameters(), "x")


def test_the_parts_cover_the_waist_closely(waisted_parts) -> None:
    obj, parts = waisted_parts
    waist = np.array([[0.012, 0.0, 0.0], [-0.012, 0.0, 0.0]])
    inside = np.max([trimesh.proximity.signed_distance(trimesh.Trimesh(v, f), waist)
                     for v, f in zip(parts.vertices, parts.faces)], axis=0)
    assert np.all(np.abs(inside) < 5e-4)


def test_a_damaged_cache_entry_is_recomputed(tmp_path, monkeypatch) -> None:
    coacd = pytest.importorskip("coacd")
    calls = []

    def hull_only(mesh, **parameters):  # a stand-in for CoACD: counts calls, returns the hull
        calls.append(parameters)
        hull = trimesh.Trimesh(mesh.vertices, mesh.indices).convex_hull
        return [(hull.vertices, hull.faces)]

    monkeypatch.setattr(coacd, "run_coacd", hull_only)
    settings = physics.DecompositionSettings(cache_dir=str(tmp_path))
    obj = physics.PhysicsObject.from_mesh(waisted_mesh())
    first = physics.convex_parts(obj, settings)
    assert not first.cached and calls[0]["threshold"] == settings.threshold
    path = tmp_path / "coacd" / f"{first.key}.npz"
    path.write_bytes(b"not an npz")
    physics.decompose._MEMORY.clear()  # as in a new process: only the damaged file is left
    second = physics.convex_parts(obj, settings)
    assert not second.cached and len(calls) == 2
    assert physics.convex_parts(obj, settings).cached and len(calls) == 2


def test_the_cache_directory_follows_the_environment(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("GRASPQP_CACHE_DIR", str(tmp_path / "here"))
    assert physics.cache_directory() == tmp_path / "here"
    monkeypatch.delenv("GRASPQP_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert physics.cache_directory() == tmp_path / "xdg" / "graspqp"
    assert physics.cache_directory(physics.DecompositionSettings(cache_dir=str(tmp_path))) == tmp_path
    with pytest.raises(InvalidInputError, match="mode"):
        physics.DecompositionSettings(mode="sometimes")
