"""Placing a model hand on k fingertip targets by damped least-squares IK: reached, refused, seeded."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import graspqp as gq
from graspqp.errors import InvalidInputError
from graspqp.hands import barrett_hand
from graspqp.hands.contact_placement import place_on_points

TOLERANCE = 1e-4


@pytest.fixture(scope="module")
def three():
    return barrett_hand(3)


def _ring(radius: float, height: float, turn: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Three fingertip centres 120° apart on a horizontal circle, and the circle's outward normals there."""
    angles = turn + np.array([0.0, 2.0, 4.0]) * np.pi / 3
    normals = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=1)
    return radius * normals + [0.0, 0.0, height], normals


def _check_placed(hand, placement, targets):
    assert placement.placed and placement.reason == ""
    q = placement.configuration
    reached = hand.fingertips(q)[list(placement.assignment)]
    assert np.max(np.linalg.norm(reached - targets, axis=1)) <= TOLERANCE
    assert placement.residual <= TOLERANCE
    assert hand.within_bounds(q, tol=1e-12)
    joints = hand.joint_values(q)  # couplings are exact: reduced coordinates
    assert joints["f2_spread"] == pytest.approx(joints["f1_spread"], abs=1e-12)
    for finger in ("f1", "f2", "f3"):
        assert joints[f"{finger}_distal"] == pytest.approx(0.342857 * joints[f"{finger}_flex"], abs=1e-9)


def test_three_fingertips_are_placed_on_an_equilibrium_of_a_sphere(three):
    sphere = gq.Sphere(0.04, fingertip_radius=three.fingertip_radius)
    targets, normals = _ring(0.04 + three.fingertip_radius, 0.0)
    np.testing.assert_allclose(sphere.signed_distance(targets), 0.0, atol=1e-12)
    _check_placed(three, place_on_points(three, targets), targets)


def test_fingertips_of_a_reachable_pose_on_the_towel_roll_are_found_again(three):
    """Targets: the fingertips of a settled start on the towel roll; the IK starts only from fitted poses."""
    from graspqp.bench import towel_roll_surface
    from graspqp.refinement import settled_starts

    roll = towel_roll_surface(three)
    start = settled_starts(roll, three, 1, seed=0, table_height=0.0)[0]
    targets = three.fingertips(start)
    placement = place_on_points(three, targets)
    _check_placed(three, placement, targets)
    # From the pose itself (initial), it is found at once.
    again = place_on_points(three, targets, initial=start)
    assert again.placed and again.tried == 1


def test_unreachable_targets_are_reported_not_raised(three):
    targets, _ = _ring(0.5, 0.0)  # 0.87 m apart: far beyond the fingers
    placement = place_on_points(three, targets, iterations=50)
    assert not placement.placed and placement.configuration is None
    assert "no start reached" in placement.reason and placement.residual > 0.1
    reachable, _ = _ring(0.06, 0.0)
    collided = place_on_points(three, reachable, is_clear=lambda q: False)
    assert not collided.placed and "collided" in collided.reason and collided.residual <= TOLERANCE


def test_bad_targets_are_refused(three):
    with pytest.raises(InvalidInputError, match="targets"):
        place_on_points(three, np.zeros((2, 3)))
    with pytest.raises(InvalidInputError, match="targets"):
        place_on_points(three, np.full((3, 3), np.nan))
    with pytest.raises(InvalidInputError, match="closing path"):
        place_on_points(gq.FreeContacts(3), _ring(0.06, 0.0)[0])


def test_the_placement_is_deterministic_by_seed(three):
    targets, _ = _ring(0.055, 0.01, turn=1.1)
    first, again = place_on_points(three, targets, seed=4), place_on_points(three, targets, seed=4)
    np.testing.assert_array_equal(first.configuration, again.configuration)
    assert first.assignment == again.assignment
    orders = {place_on_points(three, targets, seed=s).assignment for s in range(6)}
    assert len(orders) > 1  # the seed orders the assignments tried


def test_a_colliding_pose_slides_along_the_null_space_to_a_clear_one(three):
    """is_clear here refuses the first pose's spread: the slide finds another pose on the same targets."""
    targets, _ = _ring(0.055, 0.0)
    first = place_on_points(three, targets, seed=2)
    spread = first.configuration[6]
    slid = place_on_points(three, targets, seed=2, is_clear=lambda q: abs(q[6] - spread) > 0.08)
    _check_placed(three, slid, targets)
    assert abs(slid.configuration[6] - spread) > 0.08 and slid.tried == 1
