"""The adapter: graspqp surfaces, meshes, names and refine results become plain physics inputs."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspqp as gq
from graspqp import physics
from graspqp.errors import InvalidInputError


@pytest.mark.parametrize(
    "surface, kind, size",
    [
        (gq.Sphere(0.05, center=[0.0, 0.0, 0.1], fingertip_radius=0.01), "sphere", [0.05]),
        (gq.Ellipsoid([0.03, 0.04, 0.05]), "ellipsoid", [0.03, 0.04, 0.05]),
        (gq.Box([0.02, 0.04, 0.06], fingertip_radius=0.01), "box", [0.01, 0.02, 0.03]),
        (gq.Cylinder(0.02, 0.1, fingertip_radius=0.01), "cylinder", [0.02, 0.05]),
        ("sphere:0.05", "sphere", [0.05]),
    ],
)
def test_analytic_surfaces_become_mujoco_primitives(surface, kind, size) -> None:
    obj = physics.as_object(surface)
    assert obj.kind == kind
    np.testing.assert_allclose(obj.size, size)
    if isinstance(surface, gq.Surface):
        np.testing.assert_allclose(obj.centroid, surface.centroid)
        assert obj.characteristic_length == pytest.approx(surface.characteristic_length)


def test_meshes_and_offset_surfaces_become_mesh_objects() -> None:
    box = trimesh.creation.box([0.02, 0.04, 0.06])
    assert physics.as_object(box).kind == "mesh"
    offset = gq.OffsetSurface(box, 0.01)
    obj = physics.as_object(offset)
    assert obj.kind == "mesh" and obj.mesh is offset.to_mesh()
    assert obj.characteristic_length == pytest.approx(offset.characteristic_length)
    assert physics.as_object(obj) is obj
    with pytest.raises(InvalidInputError, match="cannot simulate"):
        physics.as_object(42)


def test_a_refine_result_gives_its_final_fingertips() -> None:
    surface = gq.Sphere(0.05, fingertip_radius=0.01)
    result = gq.refine(surface, surface.sample(2, rng=0))
    grasp = physics.as_grasp(result, surface)
    np.testing.assert_allclose(grasp.centers, result.points)
    np.testing.assert_allclose(grasp.contacts, result.contacts)
    assert grasp.fingertip_radius == 0.01 and grasp.bodies == ()
    wider = physics.as_grasp(result, surface, fingertip_radius=0.02)
    np.testing.assert_allclose(wider.centers, result.contacts + 0.02 * result.normals)
    point_contacts = gq.Ellipsoid([0.03, 0.04, 0.05])
    on_ellipsoid = gq.refine(point_contacts, point_contacts.sample(2, rng=0))
    assert physics.as_grasp(on_ellipsoid, point_contacts).fingertip_radius == pytest.approx(0.05 * 0.05)
    with pytest.raises(InvalidInputError, match="RefineResult"):
        physics.as_grasp({"contacts": []}, surface)


def test_a_gripper_grasp_brings_its_palm_and_links_and_fails_with_the_palm_inside() -> None:
    pytest.importorskip("mujoco")
    surface = gq.Sphere(0.05, fingertip_radius=0.0125)
    for finger_length, holds in ((0.10, True), (0.03, False)):
        gripper = gq.TwoFingerGripper(finger_length=finger_length)
        start = gripper.from_contacts([0.0625, 0.0, 0.0], [-0.0625, 0.0, 0.0], approach=(0, 0, -1))
        result = gq.refine(surface, start, hand=gripper, max_steps=5)
        grasp = physics.as_grasp(result, surface, hand=gripper)
        assert [(b.name, b.finger) for b in grasp.bodies] == [("palm", None), ("link1", 0), ("link2", 1)]
        # The jaws close along the fingertip line, towards each other.
        np.testing.assert_allclose(grasp.press_directions, [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], atol=1e-12)
        # The same grasp from the result's arrays (a report's final grasp) is the same PhysicsGrasp.
        again = physics.grasp_from_arrays(result.points, result.contacts, result.normals, surface, hand=gripper,
                                          configuration=result.configuration[-1])
        for name in ("centers", "contacts", "normals", "press_directions"):
            np.testing.assert_array_equal(getattr(again, name), getattr(grasp, name))
        assert [(b.name, b.finger) for b in again.bodies] == [(b.name, b.finger) for b in grasp.bodies]
        verdict = gq.validate(result, surface, hand=gripper)
        assert verdict.success is holds
        if not holds:
            assert verdict.status == "penetration" and verdict.settle.penetrating_body == "hand_palm"
