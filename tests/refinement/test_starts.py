"""Initial grasps: seeded, inside the hand's range, clear of the obstacles, and refused with a reason."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import TwoFingerGripper
from graspqp.limits import DEFAULT_SAFETY_DISTANCE, CollisionLimit, ObjectObstacle, TablePlane
from graspqp.refinement import clear_gripper_starts, free_contact_starts, gripper_starts, towel_roll_starts
from graspqp.refinement.starts import START_MARGIN, clear_of_obstacles, object_base_height, spun_starts


def test_free_contact_starts_are_the_surface_samples():
    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    starts = free_contact_starts(surface, 4, 3, seed=5)
    assert starts.shape == (4, 3, 3)
    assert np.array_equal(starts.reshape(-1, 3), surface.sample(12, rng=5))


def test_gripper_starts_are_seeded_and_inside_the_aperture_range():
    gripper = TwoFingerGripper(fingertip_radius=0.01)
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    first, again = gripper_starts(sphere, gripper, 3, seed=1), gripper_starts(sphere, gripper, 3, seed=1)
    assert first.shape == (3, gripper.dof) and np.array_equal(first, again)
    low, high = gripper.aperture_range
    assert all(low <= gripper.aperture(q) <= high for q in first)
    assert np.allclose(sphere.signed_distance(gripper.fingertips(first).reshape(-1, 3)), 0.0, atol=1e-9)


def test_gripper_starts_refuse_an_object_too_large_for_the_hand():
    gripper = TwoFingerGripper(fingertip_radius=0.01)
    with pytest.raises(gq.InvalidInputError, match="too large or too small"):
        gripper_starts(gq.Sphere(1.0, fingertip_radius=0.01), gripper, 2, seed=0)


def test_towel_roll_starts_are_clear_and_a_quarter_top_side(roll):
    gripper = TwoFingerGripper()
    watcher = CollisionLimit([ObjectObstacle(roll), TablePlane(0.0)], safety_distance=0.0, detection_distance=1e-3)
    starts, kinds = towel_roll_starts(gripper, roll, watcher, 4, seed=3)
    assert starts.shape == (4, gripper.dof) and kinds == ["top/side", "side/side", "side/side", "side/side"]
    assert all(clear_of_obstacles(gripper, watcher, q, 0.002) for q in starts)
    again, _ = towel_roll_starts(gripper, roll, watcher, 4, seed=3)
    assert np.array_equal(starts, again)


def test_spun_starts_say_when_no_start_is_clear(roll):
    gripper = TwoFingerGripper()

    def pair(rng, accepted):
        return np.array([0.0625, 0.0, 0.1]), np.array([-0.0625, 0.0, 0.1])

    with pytest.raises(gq.InvalidInputError, match="collision-free starts"):
        spun_starts(gripper, pair, lambda q: False, 1, seed=0)


@pytest.fixture(scope="module")
def start_objects() -> dict[str, gq.Surface]:
    """A bundled scan and an analytic solid, with the CLI's fingertip radius."""
    return {spec: gq.load_surface(spec, 0.01) for spec in ("mustard_bottle", "box:0.06,0.08,0.1")}


def test_the_table_goes_at_the_objects_lowest_point(start_objects) -> None:
    mesh = start_objects["mustard_bottle"].to_mesh()
    assert object_base_height(start_objects["mustard_bottle"]) == pytest.approx(mesh.bounds[0, 2], abs=1e-12)
    assert object_base_height(start_objects["box:0.06,0.08,0.1"]) == pytest.approx(-0.05, abs=1e-12)
    assert object_base_height(gq.Sphere(0.05, center=(0.0, 0.0, 0.2), fingertip_radius=0.01)) == pytest.approx(0.15)


@pytest.mark.parametrize("spec", ["mustard_bottle", "box:0.06,0.08,0.1"])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("with_table", [True, False])
def test_clear_gripper_starts_are_collision_free_with_the_object_and_the_table(start_objects, spec, seed, with_table) -> None:
    surface = start_objects[spec]
    gripper = TwoFingerGripper(fingertip_radius=0.01)
    table = object_base_height(surface) if with_table else None
    starts = clear_gripper_starts(surface, gripper, 5, seed=seed, table_height=table)
    assert starts.shape == (5, gripper.dof)
    obstacle, plane = ObjectObstacle(surface), TablePlane(object_base_height(surface))
    low, high = gripper.aperture_range
    for q in starts:
        assert low < gripper.aperture(q) < high
        # The fingertips touch the object (on the offset surface), never inside it ...
        assert np.all(np.abs(surface.signed_distance(gripper.fingertips(q))) <= 1e-6)
        for body in gripper.bodies(q, include_fingertips=True):
            margin = DEFAULT_SAFETY_DISTANCE[body.kind] + START_MARGIN
            if body.kind != "fingertip":  # ... the palm and links are clear of it (the exact mesh distance) ...
                assert obstacle.distance(body) >= margin
            if with_table:  # ... and every body of the table.
                assert plane.distance(body) >= margin


def test_clear_gripper_starts_come_from_every_side_the_table_allows() -> None:
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    gripper = TwoFingerGripper(fingertip_radius=0.01)

    def palm_heights(table: float | None) -> np.ndarray:
        starts = clear_gripper_starts(sphere, gripper, 12, seed=4, table_height=table)
        return np.array([gripper.bodies(q)[0].translation[2] for q in starts])

    free = palm_heights(None)
    assert free.min() < -0.05 and free.max() > 0.05  # from below and from above the sphere
    above = palm_heights(-0.05)
    assert above.min() > -0.05 and np.ptp(above) > 0.05  # above the table, from many sides
    first = clear_gripper_starts(sphere, gripper, 3, seed=0, table_height=-0.05)
    assert np.array_equal(first, clear_gripper_starts(sphere, gripper, 3, seed=0, table_height=-0.05))  # seeded
    assert not np.array_equal(first, clear_gripper_starts(sphere, gripper, 3, seed=1, table_height=-0.05))


def test_clear_gripper_starts_say_why_none_can_be_found() -> None:
    gripper = TwoFingerGripper(fingertip_radius=0.01)
    with pytest.raises(gq.InvalidInputError, match="too large or too small"):
        clear_gripper_starts(gq.Sphere(1.0, fingertip_radius=0.01), gripper, 5, seed=0)  # 1 pair in 100 fits
    with pytest.raises(gq.InvalidInputError, match="the table at z = 0.2 m leaves no room"):
        clear_gripper_starts(gq.Sphere(0.05, fingertip_radius=0.01), gripper, 2, seed=0, table_height=0.2)
    # A table just below the sphere's top leaves fingertip pairs too close together for the hand.
    with pytest.raises(gq.InvalidInputError, match="collision-free starts"):
        clear_gripper_starts(gq.Sphere(0.05, fingertip_radius=0.01), gripper, 2, seed=0, table_height=0.04)
