"""Collision limits and their obstacles: distances, rows and gradients against finite differences."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from tests.conftest import finite_difference_jacobian

from graspqp.errors import InvalidInputError
from graspqp.geometry.meshes import convex_pieces
from graspqp.hands import TwoFingerGripper
from graspqp.limits import CollisionLimit, ObjectObstacle, TablePlane
from graspqp.surfaces import Box, Ellipsoid, Sphere

from . import RHO, side_grasp, towel_roll


def distance_of(obstacle, gripper, q, name):
    body = next(b for b in gripper.bodies(q, include_fingertips=True) if b.name == name)
    return obstacle.distance(body)


def numeric_gradient(function, hand, q, eps=1e-6):
    """(dof,) central differences of a scalar function of q along the hand's tangent directions."""
    return finite_difference_jacobian(function, q, dimension=hand.dof, step=hand.integrate, eps=eps)[0]


@pytest.mark.parametrize(
    "surface",
    [towel_roll(), Sphere(0.05, center=(0, 0, 0.1)), Box([0.1, 0.08, 0.2], RHO, center=(0, 0, 0.1)),
     Ellipsoid([0.05, 0.04, 0.1], center=(0, 0, 0.1))],
    ids=["cylinder", "sphere", "box", "ellipsoid"],
)
def test_collision_gradients_match_finite_differences(surface):
    gripper = TwoFingerGripper()
    obstacle = ObjectObstacle(surface)
    limit = CollisionLimit([obstacle], detection_distance=0.2)
    rng = np.random.default_rng(7)
    checked = 0
    for trial in range(8):
        # Random hand poses near the object: the fingertip line through it, tilted.
        q = side_grasp(gripper, height=rng.uniform(0.05, 0.15), approach=rng.normal(size=3))
        q = gripper.integrate(q, np.concatenate([rng.normal(scale=0.01, size=3), rng.normal(scale=0.3, size=3), [0.0]]))
        constraint = limit.compute(gripper, q)
        corners_checked = 0
        for label, row, h in zip(constraint.labels, constraint.G, constraint.h):
            name = label.split(":")[1].split("/")[0]
            if label.count(":") == 2:
                corners_checked += 1
                if corners_checked > 2:
                    continue  # two corner rows per pose are enough, and keep the test fast
            distance = constraint.info["distances"][label]
            assert h == pytest.approx(limit.gain * (distance - limit.safety_distance["link" if "link" in name else "palm"]))
            if abs(distance) < 1e-4:
                continue  # at contact the distance is not differentiable
            eps = 1e-6 if distance > 0 else 1e-4
            if label.count(":") == 2:  # a corner row: that corner's distance to the object
                corner = int(label.rsplit(":c", 1)[1])

                def function(c, name=name, corner=corner):
                    body = next(b for b in gripper.bodies(c) if b.name == name)
                    return surface.signed_distance(body.vertices()[corner])[0] + surface.fingertip_radius

                assert function(q) == pytest.approx(distance, abs=1e-12)
            else:

                def function(c, name=name):
                    return distance_of(obstacle, gripper, c, name)

            numeric = numeric_gradient(function, gripper, q, eps=eps)
            # Clear pairs are polished to the exact closest pair; penetrating ones keep FCL's
            # EPA answer, which is approximate on curved shapes.
            tolerance = 1e-6 if distance > 0 else 1e-2
            assert np.allclose(-row, numeric, atol=tolerance), (label, distance, -row, numeric)
            checked += distance > 0
    assert checked >= 8


def test_collision_gradient_when_penetrating():
    """Signed handling: a link inside the object has d < 0 and the gradient still points out."""
    gripper = TwoFingerGripper()
    obstacle = ObjectObstacle(towel_roll())
    limit = CollisionLimit([obstacle])
    # Fingertips 2 cm inside the offset surface: the links are inside the roll.
    r = 0.05 + RHO - 0.02
    q = gripper.from_contacts([r, 0.0, 0.1], [-r, 0.0, 0.1], approach=[0.0, -1.0, 0.0])
    constraint = limit.compute(gripper, q)
    label = "collision:link1/object"
    distance = constraint.info["distances"][label]
    # The link's inner face is 15.5 mm inside the roll's side where it is deepest; the
    # minimum translation out of the curved side is a little shorter.
    assert -0.0155 <= distance < -0.01
    row = constraint.G[constraint.labels.index(label)]
    # EPA's penetration depth is noisy at the 1e-7 m level: difference over 0.1 mm.
    numeric = numeric_gradient(lambda c: distance_of(obstacle, gripper, c, "link1"), gripper, q, eps=1e-4)
    assert np.allclose(-row, numeric, atol=1e-2)
    assert row @ np.eye(7)[0] < -0.9  # moving the hand towards +x (fingertip 1 outwards) helps most
    assert constraint.h[constraint.labels.index(label)] < 0  # the row asks to move out


def test_table_rows_per_corner_and_gradient():
    gripper = TwoFingerGripper()
    table = TablePlane(0.0)
    limit = CollisionLimit([table], detection_distance=0.05)
    # Grasp low on the roll from the side, palm tilted down towards the table.
    q = side_grasp(gripper, height=0.04, approach=[0.0, -1.0, 0.4])
    constraint = limit.compute(gripper, q)
    assert constraint.rows > 0
    bodies = {b.name: b for b in gripper.bodies(q, include_fingertips=True)}
    for label, row, h in zip(constraint.labels, constraint.G, constraint.h):
        body_label = label.split(":")[1]
        name = body_label.split("/")[0]
        detail = label.split(":")[2] if label.count(":") == 2 else None
        body = bodies[name]
        if detail is None:
            function = lambda c, n=name: next(  # noqa: E731
                b for b in gripper.bodies(c, include_fingertips=True) if b.name == n).lowest_point()[2]
        else:
            index = int(detail[1:])
            function = lambda c, n=name, i=index: next(
                b for b in gripper.bodies(c, include_fingertips=True) if b.name == n).vertices()[i][2]
        distance = function(q)
        assert h == pytest.approx(limit.gain * (distance - limit.safety_distance[body.kind]))
        assert np.allclose(-row, numeric_gradient(function, gripper, q), atol=1e-7)
    assert constraint.info["distances"]
    assert any(label.startswith("collision:fingertip") for label in constraint.labels)


def test_object_obstacle_ignores_fingertips_and_far_bodies():
    gripper = TwoFingerGripper()
    limit = CollisionLimit([ObjectObstacle(towel_roll())], detection_distance=0.01)
    q = side_grasp(gripper)
    labels = limit.compute(gripper, q).labels
    # The fingertips touch the roll, the links pass ~6 mm from it, the palm is 5 cm away.
    assert {label.split(":")[1] for label in labels} == {"link1/object", "link2/object"}
    assert "collision:link1/object" in labels and "collision:link2/object" in labels
    # Corner rows: the link corners near the fingertip, each a row of its own.
    assert all(label.split(":")[2].startswith("c") for label in labels if label.count(":") == 2)
    clearances = limit.clearances(gripper, q)
    # Closest: the link's inner edge where it starts, ρ behind the fingertip centre.
    inner_edge = np.hypot(0.05 + RHO - gripper.link_thickness / 2, RHO)
    assert clearances["link1/object"] == pytest.approx(inner_edge - 0.05, abs=1e-9)
    assert clearances["palm/object"] == pytest.approx(gripper.finger_length - 0.05, abs=1e-6)
    assert "fingertip1/object" not in clearances


def test_mesh_obstacle_pieces_are_conservative():
    """Distances to the convex slab hulls never exceed the distance to the mesh itself."""
    mesh = trimesh.creation.annulus(r_min=0.02, r_max=0.05, height=0.2)  # concave: a tube
    mesh.apply_translation([0.0, 0.0, 0.1])
    obstacle = ObjectObstacle(mesh, pieces=4)
    assert obstacle.kind == "mesh" and obstacle.piece_count == 4
    pieces = convex_pieces(mesh, 4)
    union_volume = sum(trimesh.Trimesh(v, f).volume for v, f in pieces)
    assert union_volume >= mesh.volume
    gripper = TwoFingerGripper()
    rng = np.random.default_rng(3)
    for _ in range(6):
        q = side_grasp(gripper, height=rng.uniform(0.05, 0.15), approach=rng.normal(size=3))
        q = gripper.integrate(q, np.concatenate([rng.normal(scale=0.02, size=3), rng.normal(scale=0.3, size=3), [0]]))
        for body in gripper.bodies(q):
            exact = obstacle.distance(body)
            if exact >= 0:
                assert obstacle.approximate_distance(body) <= exact + 1e-6
            else:
                assert obstacle.approximate_distance(body) < 0
    # A body inside the tube's hole is clear of the mesh but inside the hull.
    inside = next(b for b in gripper.bodies(gripper.configuration([0, 0, 0.1], np.zeros(3), 0.03)) if b.name == "link1")
    assert obstacle.distance(inside) < 0 or obstacle.approximate_distance(inside) < obstacle.distance(inside)


def test_mesh_obstacle_exact_distance_matches_the_primitive():
    gripper = TwoFingerGripper()
    roll = towel_roll()
    mesh_obstacle = ObjectObstacle(roll.to_mesh(sections=256))
    primitive = ObjectObstacle(roll)
    rng = np.random.default_rng(5)
    for _ in range(4):
        q = side_grasp(gripper, height=rng.uniform(0.05, 0.15), approach=rng.normal(size=3))
        q = gripper.integrate(q, np.concatenate([[0.01, 0.0, 0.0], rng.normal(scale=0.2, size=3), [0]]))
        for body in gripper.bodies(q):
            exact = primitive.distance(body)
            if exact > 0:
                # A 256-gon inscribed in the circle is at most R (1 − cos(π/256)) = 4 µm inside it.
                assert mesh_obstacle.distance(body) == pytest.approx(exact, abs=1e-5)
    # Penetrating bodies get a negative distance on the mesh too.
    q = side_grasp(gripper)
    q[6] -= 0.05
    link = gripper.bodies(q)[1]
    assert primitive.distance(link) < 0 and mesh_obstacle.distance(link) < 0


def test_collision_limit_settings_are_checked():
    obstacle = TablePlane()
    with pytest.raises(InvalidInputError):
        CollisionLimit([])
    with pytest.raises(InvalidInputError):
        CollisionLimit([obstacle], gain=2.0)
    with pytest.raises(InvalidInputError, match="detection_distance"):
        CollisionLimit([obstacle], safety_distance=0.05, detection_distance=0.03)
    with pytest.raises(InvalidInputError):
        CollisionLimit([obstacle], safety_distance={"thumb": 0.01})
    with pytest.raises(InvalidInputError):
        TablePlane(np.nan)
    with pytest.raises(InvalidInputError):
        ObjectObstacle("a cylinder")
    with pytest.raises(InvalidInputError):
        TablePlane(watches=("elbow",))


def test_object_obstacle_of_a_solid_equals_that_of_its_surface():
    """The obstacle uses the surface's solid: giving the solid itself yields the same rows."""
    gripper = TwoFingerGripper()
    roll = towel_roll()
    from_surface = CollisionLimit([ObjectObstacle(roll)], detection_distance=0.05)
    from_solid = CollisionLimit([ObjectObstacle(roll.solid)], detection_distance=0.05)
    for height in (0.05, 0.1, 0.15):
        q = side_grasp(gripper, height=height, approach=[0.0, -1.0, 0.3])
        first, second = from_surface.compute(gripper, q), from_solid.compute(gripper, q)
        assert first.labels == second.labels and first.rows > 0
        np.testing.assert_array_equal(first.G, second.G)
        np.testing.assert_array_equal(first.h, second.h)
