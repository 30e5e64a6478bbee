"""PhysicsGrasp and HandBody: plain arrays, checked once, with the package's clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp import physics
from graspqp.errors import InvalidInputError

CONTACTS = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
NORMALS = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])


def test_from_contacts_puts_the_centres_rho_out_along_the_normals() -> None:
    grasp = physics.PhysicsGrasp.from_contacts(CONTACTS, 2.0 * NORMALS, 0.01)
    np.testing.assert_allclose(grasp.centers, [[0.06, 0.0, 0.0], [-0.06, 0.0, 0.0]])
    np.testing.assert_allclose(grasp.normals, NORMALS)
    np.testing.assert_allclose(grasp.press_directions, -NORMALS)
    assert grasp.finger_count == 2


@pytest.mark.parametrize(
    "contacts, normals, argument",
    [
        (np.array([[np.nan, 0.0, 0.0], [-0.05, 0.0, 0.0]]), NORMALS, "contacts"),
        (CONTACTS, np.array([[1.0, 0.0, np.inf], [-1.0, 0.0, 0.0]]), "normals"),
        (CONTACTS[:1], NORMALS[:1], "contacts"),  # one contact is not a grasp
        (CONTACTS, NORMALS[:, :2], "normals"),  # wrong shape
        (CONTACTS, NORMALS[:1], "normals"),  # count mismatch
        (CONTACTS, np.zeros((2, 3)), "normals"),
    ],
)
def test_bad_contacts_and_normals_are_refused_by_name(contacts, normals, argument) -> None:
    with pytest.raises(InvalidInputError) as error:
        physics.PhysicsGrasp.from_contacts(contacts, normals, 0.01)
    assert error.value.argument == argument


def test_normals_must_be_unit_and_centres_must_match_the_contacts() -> None:
    with pytest.raises(InvalidInputError, match="unit vectors"):
        physics.PhysicsGrasp(CONTACTS + 0.01 * NORMALS, CONTACTS, 2.0 * NORMALS, 0.01)
    with pytest.raises(InvalidInputError, match="contact \\+ rho \\* normal"):
        physics.PhysicsGrasp(CONTACTS, CONTACTS, NORMALS, 0.01)
    with pytest.raises(InvalidInputError, match="fingertip_radius"):
        physics.PhysicsGrasp.from_contacts(CONTACTS, NORMALS, 0.0)


def test_hand_bodies_are_checked() -> None:
    with pytest.raises(InvalidInputError, match="rotation"):
        physics.HandBody("palm", "box", [0.01] * 3, 2.0 * np.eye(3), [0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="shape"):
        physics.HandBody("palm", "capsule", [0.01] * 3, np.eye(3), [0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="half_extents"):
        physics.HandBody("palm", "box", [0.01, 0.01], np.eye(3), [0.0, 0.0, 0.0])
    link = physics.HandBody("link3", "box", [0.01] * 3, np.eye(3), [0.0, 0.0, 0.1], finger=2)
    with pytest.raises(InvalidInputError, match="finger 2"):
        physics.PhysicsGrasp.from_contacts(CONTACTS, NORMALS, 0.01, bodies=(link,))


def test_moved_moves_points_directions_and_bodies_rigidly() -> None:
    palm = physics.HandBody("palm", "box", [0.01] * 3, np.eye(3), [0.0, 0.0, 0.1])
    grasp = physics.PhysicsGrasp.from_contacts(CONTACTS, NORMALS, 0.01, bodies=(palm,))
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90° about z
    moved = grasp.moved(quarter, np.array([0.0, 0.0, 0.01]), pivot=np.zeros(3))
    np.testing.assert_allclose(moved.contacts, [[0.0, 0.05, 0.01], [0.0, -0.05, 0.01]], atol=1e-15)
    np.testing.assert_allclose(moved.normals, [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(moved.bodies[0].translation, [0.0, 0.0, 0.11])
    np.testing.assert_allclose(moved.bodies[0].rotation, quarter)
