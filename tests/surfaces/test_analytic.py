"""Analytic surfaces: frames, closest points, signed distance and curvature against finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from tests.conftest import finite_difference_jacobian

import graspqp as gq


SURFACES = {
    "sphere": gq.Sphere(0.5, center=(0.1, -0.2, 0.3)),
    "sphere_offset": gq.Sphere(0.05, fingertip_radius=0.01),
    "ellipsoid": gq.Ellipsoid([1.0, 2.0, 3.0]),
    "ellipsoid_small": gq.Ellipsoid([0.03, 0.06, 0.09], center=(0.0, 0.0, 0.1)),
    "box": gq.Box([0.1, 0.2, 0.3], fingertip_radius=0.01),
    "cylinder": gq.Cylinder(0.05, 0.2, fingertip_radius=0.01, center=(0.0, 0.0, 0.1)),
}


def _query_points(surface: gq.Surface, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    center = surface.centroid
    return center + rng.normal(size=(count, 3)) * surface.characteristic_length


@pytest.mark.parametrize("name", SURFACES)
def test_frames_are_right_handed_orthonormal(name: str) -> None:
    surface = SURFACES[name]
    query = surface.query(_query_points(surface, 500, 1))
    frame = query.frame
    identity = np.einsum("nji,njk->nik", frame, frame)
    assert np.allclose(identity, np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(frame), 1.0, atol=1e-12)
    assert np.allclose(np.cross(query.tangent1, query.tangent2), query.normal, atol=1e-12)


@pytest.mark.parametrize("name", SURFACES)
def test_closest_points_lie_on_the_surface_and_distance_is_consistent(name: str) -> None:
    surface = SURFACES[name]
    points = _query_points(surface, 500, 2)
    query = surface.query(points)
    again = surface.query(query.point)
    assert np.max(np.abs(again.distance)) < 1e-9 * surface.characteristic_length
    # |distance| is the distance to the returned point, and the normal points from it to x.
    gap = points - query.point
    assert np.allclose(np.linalg.norm(gap, axis=1), np.abs(query.distance), atol=1e-9)
    along = np.sum(gap * query.normal, axis=1)
    assert np.allclose(along, query.distance, atol=1e-9)
    # the physical contact is rho behind the fingertip centre
    assert np.allclose(query.contact + surface.fingertip_radius * query.normal, query.point, atol=1e-12)


@pytest.mark.parametrize("name", SURFACES)
def test_closest_point_is_no_farther_than_any_sampled_surface_point(name: str) -> None:
    surface = SURFACES[name]
    points = _query_points(surface, 200, 3)
    query = surface.query(points)
    samples = surface.sample(20000, rng=4)
    brute = np.min(np.linalg.norm(points[:, None, :] - samples[None], axis=2), axis=1)
    # A sampled point can never be closer than the true closest point.
    assert np.all(np.abs(query.distance) <= brute + 1e-9)


@pytest.mark.parametrize("name", SURFACES)
def test_signed_distance_sign(name: str) -> None:
    surface = SURFACES[name]
    on_surface = surface.sample(300, rng=5)
    normals = surface.query(on_surface).normal
    scale = 1e-3 * surface.characteristic_length
    assert np.all(surface.signed_distance(on_surface + scale * normals) > 0)
    assert np.all(surface.signed_distance(on_surface - scale * normals) < 0)


@pytest.mark.parametrize("name", SURFACES)
def test_curvature_matches_finite_differences_of_the_normal(name: str) -> None:
    """∂n̂/∂u = (t₁, t₂) K, checked by central differences along each tangent."""
    surface = SURFACES[name]
    query = surface.query(surface.sample(400, rng=6))
    tangents = (query.tangent1, query.tangent2)
    # All samples at once: x ⊕ δ moves every point by δ₁ t₁ + δ₂ t₂ along its own tangents.
    jacobian = finite_difference_jacobian(
        lambda points: surface.query(points).normal,
        query.point,
        dimension=2,
        step=lambda points, delta: points + delta[0] * tangents[0] + delta[1] * tangents[1],
        eps=1e-6 * surface.characteristic_length,
    )
    for column in range(2):
        derivative = jacobian[:, column].reshape(-1, 3)
        predicted = query.tangents @ query.curvature[:, :, column : column + 1]
        error = np.linalg.norm(derivative - predicted[..., 0], axis=1)
        scale = np.max(np.abs(query.curvature)) + 1.0 / surface.characteristic_length
        # Offset boxes/cylinders have curvature jumps at face/edge seams: a few samples
        # within `step` of a seam may straddle it; everything else must match tightly.
        assert np.mean(error < 1e-4 * scale) > 0.99


def test_curvature_symmetric_and_positive_semidefinite_on_convex_shapes() -> None:
    for surface in SURFACES.values():
        curvature = surface.query(_query_points(surface, 300, 7)).curvature
        assert np.allclose(curvature, np.swapaxes(curvature, 1, 2), atol=1e-12)
        assert np.all(np.linalg.eigvalsh(curvature) >= -1e-12)


def test_sphere_curvature_is_inverse_radius() -> None:
    sphere = gq.Sphere(2.0, fingertip_radius=0.5)
    curvature = sphere.query(sphere.sample(10, rng=0)).curvature
    assert np.allclose(curvature, np.eye(2) / 2.5)


def test_box_curvature_categories() -> None:
    rho = 0.01
    box = gq.Box([0.2, 0.2, 0.2], fingertip_radius=rho)
    face = box.query([[0.0, 0.0, 0.5]])
    edge = box.query([[0.5, 0.0, 0.5]])
    corner = box.query([[0.5, 0.5, 0.5]])
    assert np.allclose(face.curvature, 0.0)
    assert np.allclose(np.sort(np.linalg.eigvalsh(edge.curvature[0])), [0.0, 1.0 / rho])
    assert np.allclose(corner.curvature[0], np.eye(2) / rho)
    assert np.allclose(corner.normal, np.ones(3) / np.sqrt(3))
    assert np.allclose(corner.contact, [0.1, 0.1, 0.1])


def test_cylinder_side_cap_rim() -> None:
    rho = 0.01
    cylinder = gq.Cylinder(0.05, 0.2, fingertip_radius=rho)
    side = cylinder.query([[0.3, 0.0, 0.0]])
    cap = cylinder.query([[0.01, 0.0, 0.5]])
    rim = cylinder.query([[0.3, 0.0, 0.35]])
    assert np.allclose(np.sort(np.linalg.eigvalsh(side.curvature[0])), [0.0, 1.0 / 0.06])
    assert np.allclose(cap.curvature, 0.0)
    assert np.allclose(cap.normal, [[0, 0, 1]])
    eig = np.sort(np.linalg.eigvalsh(rim.curvature[0]))
    cos_phi = 1 / np.sqrt(2)  # the query point lies on the 45° line from the rim
    assert np.allclose(eig, [cos_phi / (0.05 + rho * cos_phi), 1.0 / rho])


def test_inside_points_project_to_nearest_face() -> None:
    box = gq.Box([0.2, 0.4, 0.6], fingertip_radius=0.01)
    query = box.query([[0.09, 0.0, 0.0]])
    assert np.allclose(query.normal, [[1, 0, 0]])
    assert np.isclose(query.distance[0], -(0.01 + 0.01))
    ellipsoid = gq.Ellipsoid([1.0, 2.0, 3.0])
    inside = ellipsoid.query([[0.5, 0.1, 0.1]])
    assert inside.distance[0] < 0
    assert np.isclose(np.sum(inside.point**2 / np.array([1.0, 4.0, 9.0])), 1.0)


def test_ellipsoid_sampling_is_area_uniform() -> None:
    """On a long prolate spheroid, area per unit length along the axis is nearly constant away from the tips."""
    ellipsoid = gq.Ellipsoid([0.1, 0.1, 1.0])
    samples = ellipsoid.sample(200000, rng=8)
    counts, _ = np.histogram(samples[:, 2], bins=[-0.4, -0.2, 0.0, 0.2, 0.4])
    # exact band areas ∝ ∫ 2π r(z) sqrt(1 + r'(z)²) dz; for this spheroid within 10% of each other
    assert counts.max() / counts.min() < 1.12
    # and a naive direction-scaling sampler would crowd the tips; uniform area does not
    tips = np.mean(np.abs(samples[:, 2]) > 0.9)
    assert tips < 0.08


@pytest.mark.parametrize(
    "make",
    [
        lambda: gq.Sphere(0.0),
        lambda: gq.Sphere(-1.0),
        lambda: gq.Sphere(1.0, fingertip_radius=-0.1),
        lambda: gq.Ellipsoid([1.0, 0.0, 2.0]),
        lambda: gq.Ellipsoid([1.0, 2.0]),
        lambda: gq.Ellipsoid([1.0, np.nan, 2.0]),
        lambda: gq.Box([0.1, 0.1, 0.1], fingertip_radius=0.0),
        lambda: gq.Box([0.1, -0.1, 0.1], fingertip_radius=0.01),
        lambda: gq.Cylinder(0.05, 0.2, fingertip_radius=0.0),
        lambda: gq.Cylinder(0.05, 0.0, fingertip_radius=0.01),
    ],
)
def test_bad_shape_parameters_raise_package_error(make) -> None:
    with pytest.raises(gq.InvalidInputError) as info:
        make()
    assert str(info.value)
