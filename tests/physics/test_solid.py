"""PhysicsObject: the primitives' closed-form mass properties agree with trimesh's meshes of them."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from graspqp import physics
from graspqp.errors import InvalidInputError, MeshError


def _mesh_unit_inertia(mesh) -> np.ndarray:
    return mesh.moment_inertia / mesh.volume


@pytest.mark.parametrize(
    "obj, mesh",
    [
        (physics.PhysicsObject.sphere(0.05), trimesh.creation.icosphere(subdivisions=5, radius=0.05)),
        (physics.PhysicsObject.box([0.01, 0.02, 0.03]), trimesh.creation.box([0.02, 0.04, 0.06])),
        (physics.PhysicsObject.cylinder(0.02, 0.05), trimesh.creation.cylinder(radius=0.02, height=0.1, sections=256)),
    ],
)
def test_primitive_inertia_matches_the_mesh(obj, mesh) -> None:
    np.testing.assert_allclose(obj.unit_inertia, _mesh_unit_inertia(mesh), rtol=2e-3, atol=1e-12)
    from_mesh = physics.PhysicsObject.from_mesh(mesh)
    np.testing.assert_allclose(from_mesh.unit_inertia, _mesh_unit_inertia(mesh))
    np.testing.assert_allclose(from_mesh.centroid, 0.0, atol=1e-12)


def test_ellipsoid_inertia_and_lengths() -> None:
    ellipsoid = physics.PhysicsObject.ellipsoid([1.0, 2.0, 3.0], center=[0.1, 0.0, 0.0])
    np.testing.assert_allclose(np.diag(ellipsoid.unit_inertia), [13 / 5, 10 / 5, 5 / 5])
    assert ellipsoid.characteristic_length == 3.0
    np.testing.assert_allclose(ellipsoid.centroid, [0.1, 0.0, 0.0])
    assert physics.PhysicsObject.box([3.0, 4.0, 12.0]).characteristic_length == pytest.approx(13.0)
    assert physics.PhysicsObject.cylinder(3.0, 4.0).characteristic_length == pytest.approx(5.0)


def test_open_meshes_take_their_mass_from_the_hull_and_hashes_see_the_content() -> None:
    box = trimesh.creation.box([0.02, 0.04, 0.06])
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2])
    obj = physics.PhysicsObject.from_mesh(open_box)
    np.testing.assert_allclose(obj.unit_inertia, _mesh_unit_inertia(box), rtol=1e-9)
    moved = box.copy()
    moved.apply_translation([0.001, 0.0, 0.0])
    assert physics.PhysicsObject.from_mesh(box).content_hash() != physics.PhysicsObject.from_mesh(moved).content_hash()
    assert physics.PhysicsObject.from_mesh(box).content_hash() == physics.PhysicsObject.from_mesh(box.copy()).content_hash()


def test_bad_objects_are_refused() -> None:
    with pytest.raises(InvalidInputError, match="unknown object kind"):
        physics.PhysicsObject("torus", [1.0])
    with pytest.raises(InvalidInputError, match="> 0"):
        physics.PhysicsObject.sphere(-1.0)
    with pytest.raises(InvalidInputError, match="size"):
        physics.PhysicsObject("box", [1.0, 2.0])
    with pytest.raises(InvalidInputError, match="trimesh"):
        physics.PhysicsObject.from_mesh("not a mesh")
    with pytest.raises(MeshError, match="empty"):
        physics.PhysicsObject.from_mesh(trimesh.Trimesh())
