"""Escapes (graspqp.refinement.escapes): antipodal shots and pinches through the centroid."""

import numpy as np

import graspqp as gq
from graspqp.refinement.escapes import antipodal_shot, escape_contacts


def test_antipodal_shot_on_a_sphere():
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    x = np.array([0.0, 0.06, 0.0])
    far = antipodal_shot(sphere, x, -np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(far, [0.0, -0.06, 0.0], atol=1e-8)


def test_escapes_shoot_antipodal_then_through_the_centroid():
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    points = np.array([[0.0, 0.06, 0.0], [0.06, 0.0, 0.0]])
    normals = points / 0.06
    tangents = np.array([[[1.0, 0, 0], [0, 0, 1.0]], [[0, 1.0, 0], [0, 0, 1.0]]])
    rng = np.random.default_rng(0)
    first = escape_contacts(sphere, points, normals, tangents, 0, 0.06, rng)
    np.testing.assert_allclose(first, [[0.0, 0.06, 0.0], [0.0, -0.06, 0.0]], atol=1e-8)
    second = escape_contacts(sphere, points, normals, tangents, 1, 0.06, rng)
    np.testing.assert_allclose(second[0], -second[1], atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(second, axis=1), 0.06, atol=1e-8)


def test_hands_never_escape():
    from graspqp.hands import FreeContacts
    from graspqp.limits import default_limits

    sphere = gq.Sphere(0.05)
    hand = FreeContacts(2, aperture_range=(0.0, 0.06))
    start = sphere.project(np.array([[0.04, 0.03, 0.0], [0.04, 0.0, 0.03]]))
    result = gq.refine(sphere, start.ravel(), "exact", hand=hand, limits=default_limits(hand, sphere), max_steps=100,
                       closure=None)
    assert result.outcome.escapes == 0
