"""Residuals and Jacobians (eqs. 2–7) against finite differences on every analytic surface."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.residuals import exact_moment_jacobian

SURFACES = [
    gq.Sphere(0.7),
    gq.Ellipsoid([1.0, 2.0, 3.0]),
    gq.Ellipsoid([0.03, 0.05, 0.02], center=(0.1, 0.0, 0.0)),
    gq.Box([0.1, 0.2, 0.3], fingertip_radius=0.02),
    gq.Cylinder(0.05, 0.2, fingertip_radius=0.01),
]
IDS = ["sphere", "ellipsoid", "small_ellipsoid", "box", "cylinder"]


def _residuals_at(surface: gq.Surface, points: np.ndarray) -> gq.Residuals:
    query = surface.query(points.reshape(-1, 3))
    count = points.shape[-2]
    shape = (-1, count, 3)
    return gq.compute_residuals(
        query.point.reshape(shape),
        query.normal.reshape(shape),
        query.tangent1.reshape(shape),
        query.tangent2.reshape(shape),
        query.curvature.reshape(-1, count, 2, 2),
    )


def _finite_difference(surface: gq.Surface, residuals: gq.Residuals, quantity: str, step: float) -> np.ndarray:
    """(B, 3, 2k) central differences of f or m, moving each contact along its tangents."""
    batch, count = residuals.points.shape[:2]
    columns = []
    for index in range(count):
        for tangent in (residuals.tangent1, residuals.tangent2):
            shifted = []
            for sign in (1.0, -1.0):
                points = residuals.points.copy()
                points[:, index] += sign * step * tangent[:, index]
                # Back onto the surface: the projection moves the point by O(step²) only.
                moved = _residuals_at(surface, points)
                shifted.append(getattr(moved, quantity))
            columns.append((shifted[0] - shifted[1]) / (2 * step))
    return np.stack(columns, axis=-1)


def _smooth_samples(surface: gq.Surface, count: int, contacts: int, seed: int) -> np.ndarray:
    """Random grasps, on offset boxes and cylinders kept 5 mm away from curvature seams
    (where one-sided derivatives differ)."""
    points = surface.sample(count * contacts * 3, rng=seed)
    margin = 5e-3
    local = surface.query(points).contact - surface.centroid
    if isinstance(surface, gq.Box):
        # exactly one coordinate (the face's) near its bound
        points = points[np.sum(np.abs(local) > surface.half_extents - margin, axis=1) == 1]
    elif isinstance(surface, gq.Cylinder):
        radial = np.hypot(local[:, 0], local[:, 1])
        inside_cap = radial < surface.radius - margin
        inside_side = np.abs(local[:, 2]) < surface.height / 2 - margin
        points = points[inside_cap ^ inside_side]
    return points[: count * contacts].reshape(count, contacts, 3)


@pytest.mark.parametrize("surface", SURFACES, ids=IDS)
@pytest.mark.parametrize("contacts", [2, 3])
def test_force_jacobian_times_curvature_is_the_true_force_derivative(surface: gq.Surface, contacts: int) -> None:
    residuals = _residuals_at(surface, _smooth_samples(surface, 40, contacts, seed=1))
    step = 1e-6 * surface.characteristic_length
    numeric = _finite_difference(surface, residuals, "force", step)
    analytic = residuals.force_jacobian @ residuals.curvature_matrix
    scale = 1.0 / surface.characteristic_length + np.max(np.abs(residuals.curvature))
    assert np.max(np.abs(numeric - analytic)) < 1e-5 * scale


@pytest.mark.parametrize("surface", SURFACES, ids=IDS)
def test_exact_moment_jacobian_matches_finite_differences(surface: gq.Surface) -> None:
    residuals = _residuals_at(surface, _smooth_samples(surface, 40, 3, seed=2))
    step = 1e-6 * surface.characteristic_length
    numeric = _finite_difference(surface, residuals, "moment", step)
    assert np.max(np.abs(numeric - exact_moment_jacobian(residuals))) < 1e-5


def test_planar_moment_jacobian_is_exact_at_zero_curvature_and_force_equilibrium() -> None:
    """Opposite faces of a box: K = 0 and f = 0, so ∂m/∂u = Ĵ_m with nothing dropped."""
    box = gq.Box([0.2, 0.3, 0.4], fingertip_radius=0.01)
    points = np.array([[[0.11, 0.03, -0.05], [-0.11, -0.08, 0.1]]])
    residuals = _residuals_at(box, points)
    assert np.allclose(residuals.force, 0.0)
    numeric = _finite_difference(box, residuals, "moment", 1e-6)
    assert np.allclose(numeric, residuals.moment_jacobian, atol=1e-8)
    assert np.allclose(exact_moment_jacobian(residuals), residuals.moment_jacobian, atol=1e-12)


def test_jacobian_layout_matches_the_paper() -> None:
    residuals = _residuals_at(gq.Sphere(1.0), gq.Sphere(1.0).sample(3, rng=3)[None])
    force_jacobian = residuals.force_jacobian[0]
    moment_jacobian = residuals.moment_jacobian[0]
    for index in range(3):
        assert np.allclose(force_jacobian[:, 2 * index], residuals.tangent1[0, index])
        assert np.allclose(force_jacobian[:, 2 * index + 1], residuals.tangent2[0, index])
        assert np.allclose(moment_jacobian[:, 2 * index], -residuals.tangent2[0, index])
        assert np.allclose(moment_jacobian[:, 2 * index + 1], residuals.tangent1[0, index])
    block = residuals.curvature_matrix[0]
    assert np.allclose(block, np.eye(6))  # unit sphere: K = I, so Ĵ_f = J_f


def test_residual_values() -> None:
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    points = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    assert np.allclose(gq.force_residual(normals), 0.0)
    assert np.allclose(gq.moment_residual(points, normals), 0.0)
    # Parallel normals offset sideways: a pure couple about the centroid.
    offset = points + np.array([[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]])
    assert np.allclose(gq.moment_residual(offset, normals), [0.0, -1.0, 0.0])
    # The moment about the centroid ignores a common translation.
    assert np.allclose(gq.moment_residual(offset + 7.0, normals), gq.moment_residual(offset, normals))


_NORMALS = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
_TANGENT1 = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
_TANGENT2 = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])


@pytest.mark.parametrize(
    "arrays, fragment",
    [
        ((_NORMALS[:1], _NORMALS[:1], _TANGENT1[:1], _TANGENT2[:1]), "at least two"),
        ((np.zeros((2, 2)), _NORMALS, _TANGENT1, _TANGENT2), "shape"),
        ((_NORMALS, np.full((2, 3), np.nan), _TANGENT1, _TANGENT2), "NaN"),
        ((_NORMALS, _NORMALS, _TANGENT1[:1], _TANGENT2), "shape"),
    ],
)
def test_bad_residual_input(arrays: tuple, fragment: str) -> None:
    with pytest.raises(gq.InvalidInputError, match=fragment):
        gq.compute_residuals(*arrays)


def test_bad_curvature_shape() -> None:
    with pytest.raises(gq.InvalidInputError, match="curvature"):
        gq.compute_residuals(_NORMALS, _NORMALS, _TANGENT1, _TANGENT2, curvature=np.zeros((2, 3, 3)))
