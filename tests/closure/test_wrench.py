"""The primitive wrench matrix W: columns, torsion, frames, scaling, batches, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.closure import primitive_wrench_matrix, primitive_wrench_matrix_batch
from graspqp.closure.contacts import cone_angles
from graspqp.errors import InvalidInputError
from graspqp.surfaces.base import tangent_frame

from .grasps import equator


def test_soft_torsion_enters_w_as_gamma_over_length_about_the_normal():
    points = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, -2.0]])
    w = primitive_wrench_matrix(points, points, mu=0.5, contact="soft", torsion=0.1,
                                characteristic_length=4.0)
    # Contact 0, generator 8: force −n̂ = −z, torque (p × f + γ n̂)/L = (0 + 0.1 z)/4.
    np.testing.assert_allclose(w[:, 8], [0, 0, -1, 0, 0, 0.025], atol=1e-15)
    np.testing.assert_allclose(w[:, 9], [0, 0, -1, 0, 0, -0.025], atol=1e-15)


def test_wrench_columns_are_force_and_scaled_torque_about_the_centroid():
    points = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    normals = points.copy()
    w = primitive_wrench_matrix(points, normals, mu=0.5, contact="hard", edges=4, characteristic_length=2.0)
    assert w.shape == (6, 12)
    centroid = points.mean(axis=0)
    t1, t2 = tangent_frame(normals)
    for i in range(3):
        for j, theta in enumerate(cone_angles(4)):
            force = -normals[i] + 0.5 * (np.cos(theta) * t1[i] + np.sin(theta) * t2[i])
            torque = np.cross(points[i] - centroid, force) / 2.0
            np.testing.assert_allclose(w[:, 4 * i + j], np.concatenate([force, torque]), atol=1e-14)


def test_default_length_is_max_contact_distance_from_centroid():
    points = equator(3, radius=0.07)
    w_default = primitive_wrench_matrix(points, points, mu=0.5, contact="hard")
    w_explicit = primitive_wrench_matrix(points, points, mu=0.5, contact="hard", characteristic_length=0.07)
    np.testing.assert_allclose(w_default, w_explicit, atol=1e-14)


@pytest.mark.parametrize("scale", [0.01, 100.0])
@pytest.mark.parametrize("contact", ["hard", "soft"])
def test_w_is_unchanged_when_object_and_contacts_are_scaled(scale, contact):
    rng = np.random.default_rng(3)
    points = rng.normal(size=(3, 3))
    normals = rng.normal(size=(3, 3))
    w = primitive_wrench_matrix(points, normals, mu=0.4, contact=contact)
    w_scaled = primitive_wrench_matrix(scale * points, normals, mu=0.4, contact=contact)
    np.testing.assert_allclose(w_scaled, w, atol=1e-12)
    # ... also with an explicit characteristic length scaled with the object.
    w_len = primitive_wrench_matrix(points, normals, mu=0.4, contact=contact, characteristic_length=1.7)
    w_len_scaled = primitive_wrench_matrix(
        scale * points, normals, mu=0.4, contact=contact, characteristic_length=1.7 * scale
    )
    np.testing.assert_allclose(w_len_scaled, w_len, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.floats(-np.pi, np.pi), st.integers(3, 12), st.integers(0, 2**31 - 1))
def test_rotating_tangent_frames_is_a_phase_change(angle, edges, seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(3, 3))
    normals = rng.normal(size=(3, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    t1, t2 = tangent_frame(normals)
    rotated = np.cos(angle) * t1 + np.sin(angle) * t2
    w_rotated = primitive_wrench_matrix(points, normals, mu=0.5, contact="hard", edges=edges, tangent1=rotated)
    w_phase = primitive_wrench_matrix(points, normals, mu=0.5, contact="hard", edges=edges, phase=angle)
    np.testing.assert_allclose(w_rotated, w_phase, atol=1e-12)


def test_given_tangents_are_projected_and_normals_normalised():
    points = equator(3)
    normals = 3.0 * points
    tilted_t1 = np.array([[0, 1, 0.2], [0, 0, 1], [0, 0, 1]], dtype=float) + 0.1 * points
    w = primitive_wrench_matrix(points, normals, mu=0.5, contact="hard", tangent1=tilted_t1)
    clean_t1 = tilted_t1 - np.sum(tilted_t1 * points, axis=1, keepdims=True) * points
    clean_t1 /= np.linalg.norm(clean_t1, axis=1, keepdims=True)
    np.testing.assert_allclose(w, primitive_wrench_matrix(points, points, mu=0.5, contact="hard", tangent1=clean_t1), atol=1e-14)


def test_batch_equals_single():
    rng = np.random.default_rng(5)
    points = rng.normal(size=(4, 3, 3))
    normals = rng.normal(size=(4, 3, 3))
    batch = primitive_wrench_matrix_batch(points, normals, mu=0.3, contact="soft")
    for i in range(4):
        np.testing.assert_allclose(batch[i], primitive_wrench_matrix(points[i], normals[i], mu=0.3, contact="soft"))


@pytest.mark.parametrize(
    ("points", "normals", "match"),
    [
        (np.ones((3, 3)) * np.nan, np.ones((3, 3)), "points contains NaN"),
        (equator(3), np.array([[1.0, 0, 0], [0, 0, 0], [0, 1, 0]]), "non-zero"),
        (equator(3), equator(2), "same shape"),
        (equator(3)[:, :2], equator(3)[:, :2], r"\(k, 3\)"),
        (equator(1), equator(1), "at least two contacts"),
        (np.zeros((2, 3)), np.eye(3)[:2], "coincide"),
        ("abc", equator(3), "numeric"),
    ],
)
def test_bad_grasps_raise_invalid_input(points, normals, match):
    with pytest.raises(InvalidInputError, match=match):
        primitive_wrench_matrix(points, normals)


def test_bad_optional_arguments_raise_invalid_input():
    p = equator(3)
    with pytest.raises(InvalidInputError, match="characteristic_length"):
        primitive_wrench_matrix(p, p, characteristic_length=-1.0)
    with pytest.raises(InvalidInputError, match="center"):
        primitive_wrench_matrix(p, p, center=[0.0, 1.0])
    with pytest.raises(InvalidInputError, match="tangent1"):
        primitive_wrench_matrix(p, p, tangent1=p)  # parallel to the normals
    with pytest.raises(InvalidInputError, match="tangent1"):
        primitive_wrench_matrix(p, p, tangent1=np.ones((2, 3)))
    with pytest.raises(InvalidInputError, match=r"\(B, k, 3\)"):
        primitive_wrench_matrix_batch(p, p)
    with pytest.raises(InvalidInputError, match="phase"):
        primitive_wrench_matrix(p, p, phase=math.inf)
