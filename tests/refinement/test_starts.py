"""Initial grasps: seeded, inside the hand's range, clear of the obstacles, and refused with a reason."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import TwoFingerGripper
from graspqp.limits import CollisionLimit, ObjectObstacle, TablePlane
from graspqp.refinement import free_contact_starts, gripper_starts, towel_roll_starts
from graspqp.refinement.starts import clear_of_obstacles, spun_starts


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
