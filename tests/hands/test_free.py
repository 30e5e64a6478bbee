"""FreeContacts: q = the stacked contact positions, J = I; aperture, bounds, bodies, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError, UnknownNameError
from graspqp.hands import FreeContacts

from tests.conftest import finite_difference_jacobian


def test_free_contacts_identity_jacobian_and_integration():
    hand = FreeContacts(3)
    q = np.arange(9, dtype=float)
    assert hand.dof == 9 and hand.contact_count == 3
    assert np.array_equal(hand.jacobian(q), np.eye(9))
    dq = np.linspace(-1, 1, 9)
    assert np.array_equal(hand.integrate(q, dq), q + dq)
    assert np.allclose(hand.difference(q + dq, q), dq)
    assert np.array_equal(hand.fingertips(q), q.reshape(3, 3))
    assert hand.fingertips(np.stack([q, q])).shape == (2, 3, 3)


def test_free_contacts_aperture_gradient_matches_finite_differences():
    hand = FreeContacts(3, aperture_range=(0.0, 1.0))
    rng = np.random.default_rng(4)
    q = rng.normal(size=9)
    numeric = finite_difference_jacobian(hand.aperture, q, dimension=hand.dof, step=hand.integrate)[0]
    assert np.allclose(hand.aperture_gradient(q), numeric, atol=1e-8)
    points = q.reshape(3, 3)
    widest = max(np.linalg.norm(points[i] - points[j]) for i in range(3) for j in range(3))
    assert hand.aperture(q) == pytest.approx(widest)


def test_free_contacts_bounds_and_bodies():
    hand = FreeContacts(2, fingertip_radius=0.01, workspace=([-1, -1, 0], [1, 1, 2]))
    q = np.array([0.0, 0.0, 0.5, 0.2, 0.0, 0.5])
    assert hand.within_bounds(q)
    assert not hand.within_bounds(q - np.array([0, 0, 1.0, 0, 0, 0]))
    assert hand.bodies(q) == ()
    spheres = hand.bodies(q, include_fingertips=True)
    assert [b.name for b in spheres] == ["fingertip1", "fingertip2"]
    assert np.allclose(spheres[1].lowest_point(), [0.2, 0.0, 0.49])
    J = hand.point_jacobian(q, "fingertip2", spheres[1].translation)
    assert np.array_equal(J[:, 3:], np.eye(3)) and not np.any(J[:, :3])


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        ({"contact_count": 1}, "contact_count"),
        ({"aperture_range": (0.2, 0.1)}, "aperture_range"),
        ({"aperture_range": (np.nan, 0.1)}, "aperture_range"),
        ({"fingertip_radius": -0.01}, "fingertip_radius"),
        ({"workspace": ([0, 0, 0], [0, 1, 1])}, "workspace"),
    ],
)
def test_free_contacts_rejects_bad_settings(kwargs, argument):
    with pytest.raises(InvalidInputError) as error:
        FreeContacts(**kwargs)
    assert error.value.argument == argument


def test_free_contacts_rejects_bad_configurations():
    hand = FreeContacts(2)
    with pytest.raises(InvalidInputError, match="shape"):
        hand.fingertips(np.zeros(5))
    with pytest.raises(InvalidInputError, match="NaN"):
        hand.jacobian(np.full(6, np.nan))
    with pytest.raises(UnknownNameError):
        hand.point_jacobian(np.zeros(6), "palm", np.zeros(3))
