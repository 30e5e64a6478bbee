"""TwoFingerGripper: kinematics against finite differences, integration on SO(3), bodies, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.errors import InvalidInputError, UnknownNameError
from graspqp.hands import Body, FreeContacts, TwoFingerGripper

from tests.conftest import finite_difference_jacobian


def random_gripper_configuration(gripper, rng):
    low, high = gripper.aperture_range
    rotation = rng.normal(size=3)
    rotation *= rng.uniform(0, np.pi) / np.linalg.norm(rotation)
    return np.concatenate([rng.uniform(-0.3, 0.3, 3), rotation, [rng.uniform(low, high)]])



def test_gripper_jacobian_matches_finite_differences():
    gripper = TwoFingerGripper()
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = random_gripper_configuration(gripper, rng)
        numeric = finite_difference_jacobian(gripper.fingertips, q, dimension=gripper.dof, step=gripper.integrate)
        assert np.allclose(gripper.jacobian(q), numeric, atol=1e-8)


def test_gripper_point_jacobians_match_finite_differences():
    gripper = TwoFingerGripper()
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = random_gripper_configuration(gripper, rng)
        for index, body in enumerate(gripper.bodies(q, include_fingertips=True)):
            corner_index = int(rng.integers(len(body.vertices())))

            def corner(config, index=index, corner_index=corner_index):
                return gripper.bodies(config, include_fingertips=True)[index].vertices()[corner_index]

            point = body.vertices()[corner_index]
            numeric = finite_difference_jacobian(corner, q, dimension=gripper.dof, step=gripper.integrate)
            assert np.allclose(gripper.point_jacobian(q, body.name, point), numeric, atol=1e-8), body.name


def test_gripper_fingertip_jacobian_agrees_with_point_jacobian():
    gripper = TwoFingerGripper()
    q = random_gripper_configuration(gripper, np.random.default_rng(2))
    tips = gripper.fingertips(q)
    J = gripper.jacobian(q)
    assert np.allclose(J[0:3], gripper.point_jacobian(q, "fingertip1", tips[0]))
    assert np.allclose(J[3:6], gripper.point_jacobian(q, "fingertip2", tips[1]))


def test_gripper_redundant_rotation_keeps_fingertips_fixed():
    """Rotation about the fingertip line is the one null-space direction of J."""
    gripper = TwoFingerGripper()
    q = random_gripper_configuration(gripper, np.random.default_rng(3))
    _, R, _ = gripper.frame(q)
    spin = np.concatenate([np.zeros(3), R[:, 1], [0.0]])
    assert np.allclose(gripper.jacobian(q) @ spin, 0.0, atol=1e-14)
    moved = gripper.integrate(q, 0.7 * spin)
    assert np.allclose(gripper.fingertips(moved), gripper.fingertips(q), atol=1e-12)
    palm_before = gripper.bodies(q)[0].translation
    palm_after = gripper.bodies(moved)[0].translation
    assert np.linalg.norm(palm_after - palm_before) > 0.05
    assert np.linalg.matrix_rank(gripper.jacobian(q)) == 6


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_gripper_integrate_difference_inverse(seed):
    gripper = TwoFingerGripper()
    rng = np.random.default_rng(seed)
    q = random_gripper_configuration(gripper, rng)
    dq = rng.normal(size=7) * np.array([0.05, 0.05, 0.05, 0.5, 0.5, 0.5, 0.01])
    q1 = gripper.integrate(q, dq)
    assert np.allclose(gripper.difference(q1, q), dq, atol=1e-10)
    # Positions and aperture add exactly: bounds on them are exact linear rows.
    finite = np.isfinite(gripper.lower)
    assert np.allclose(gripper.coordinates(q1)[finite], (gripper.coordinates(q) + dq)[finite], atol=1e-14)
    assert np.allclose(gripper.coordinates(q1)[:3], gripper.coordinates(q)[:3] + dq[:3], atol=1e-14)
    # A batch integrates like its rows.
    batch = gripper.integrate(np.stack([q, q]), np.stack([dq, -dq]))
    assert np.allclose(batch[0], q1) and np.allclose(batch[1], gripper.integrate(q, -dq))


def test_gripper_from_contacts_places_fingertips_and_palm():
    gripper = TwoFingerGripper()
    p1, p2 = np.array([0.0625, 0.0, 0.1]), np.array([-0.0625, 0.0, 0.1])
    approach = np.array([0.3, 1.0, 0.2])  # not orthogonal to the line: only its orthogonal part counts
    q = gripper.from_contacts(p1, p2, approach=approach)
    assert np.allclose(gripper.fingertips(q), [p1, p2], atol=1e-14)
    assert gripper.aperture(q) == pytest.approx(0.125)
    _, R, _ = gripper.frame(q)
    expected_z = np.array([0.0, 1.0, 0.2]) / np.linalg.norm([0.0, 1.0, 0.2])
    assert np.allclose(R[:, 2], expected_z)
    palm = gripper.bodies(q)[0]
    # The palm is behind the fingertips, ℓ + t/2 back along the approach.
    centre = (p1 + p2) / 2
    assert np.allclose(palm.translation, centre - (gripper.finger_length + gripper.palm_extents[2] / 2) * expected_z)


def test_gripper_bodies_geometry():
    gripper = TwoFingerGripper()
    q = gripper.from_contacts([0.05, 0, 0], [-0.05, 0, 0], approach=[0, 0, -1])
    palm, link1, link2 = gripper.bodies(q)
    assert [b.kind for b in (palm, link1, link2)] == ["palm", "link", "link"]
    # From above: the palm and links are above the fingertip line.
    assert palm.vertices()[:, 2].min() == pytest.approx(gripper.finger_length)
    assert link1.vertices()[:, 2].min() == pytest.approx(gripper.fingertip_radius)
    assert link1.vertices()[:, 2].max() == pytest.approx(gripper.finger_length)
    assert np.allclose(link1.translation[:2], [0.05, 0.0])
    assert isinstance(palm, Body) and palm.radius > 0
    lowest = gripper.bodies(q, include_fingertips=True)[3].lowest_point()
    assert np.allclose(lowest, [0.05, 0.0, -gripper.fingertip_radius])


def test_gripper_bounds():
    gripper = TwoFingerGripper(workspace=([-1, -1, 0], [1, 1, 1]))
    low, high = gripper.aperture_range
    assert gripper.lower[6] == low and gripper.upper[6] == high
    assert np.all(np.isinf(gripper.lower[3:6]))
    q = gripper.configuration([0, 0, 0.5], np.eye(3), 0.1)
    assert gripper.within_bounds(q)
    assert not gripper.within_bounds(gripper.integrate(q, np.array([0, 0, -0.6, 0, 0, 0, 0])))
    assert np.array_equal(gripper.aperture_gradient(q), np.eye(7)[6])


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda g: g.from_contacts([0, 0, 0], [0.5, 0, 0]), "point2"),
        (lambda g: g.from_contacts([0, 0, 0], [0.1, 0, 0], approach=[1, 0, 0]), "approach"),
        (lambda g: g.configuration([0, 0, 0], np.diag([1.0, 1.0, -1.0]), 0.1), "rotation"),
        (lambda g: g.configuration([0, 0, 0], np.zeros(3), 0.5), "aperture"),
        (lambda g: g.fingertips(np.zeros(6)), "q"),
        (lambda g: g.integrate(np.zeros(7), np.full(7, np.inf)), "dq"),
        (lambda g: TwoFingerGripper(link_thickness=0.05), "link_thickness"),
        (lambda g: TwoFingerGripper(aperture_range=(0.001, 0.1)), "aperture_range"),
        (lambda g: TwoFingerGripper(finger_length=0.01), "finger_length"),
        (lambda g: TwoFingerGripper(palm_extents=(0.1, 0.0, 0.1)), "palm_extents"),
    ],
)
def test_gripper_rejects_bad_input(call, argument):
    with pytest.raises(InvalidInputError) as error:
        call(TwoFingerGripper())
    assert error.value.argument == argument


def test_gripper_unknown_body():
    gripper = TwoFingerGripper()
    q = gripper.configuration([0, 0, 0], np.zeros(3), 0.1)
    with pytest.raises(UnknownNameError, match="palm"):
        gripper.point_jacobian(q, "thumb", np.zeros(3))


def test_point_gradients_batch_equals_single_rows():
    rng = np.random.default_rng(9)
    gripper = TwoFingerGripper()
    q = random_gripper_configuration(gripper, rng)
    names = ["palm", "link1", "link2", "fingertip1", "fingertip2"]
    points = rng.normal(size=(5, 3))
    directions = rng.normal(size=(5, 3))
    batch = gripper.point_gradients(q, names, points, directions)
    for row, name, point, direction in zip(batch, names, points, directions):
        assert np.allclose(row, direction @ gripper.point_jacobian(q, name, point))
        assert np.allclose(row, gripper.point_gradient(q, name, point, direction))
    hand = FreeContacts(2)
    q = rng.normal(size=6)
    rows = hand.point_gradients(q, ["fingertip2"], points[:1], directions[:1])
    assert np.allclose(rows[0], directions[0] @ hand.point_jacobian(q, "fingertip2", points[0]))
