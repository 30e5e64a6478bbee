"""Analytic solids: closest point, signed distance, normal and Hessian against brute force and
finite differences, the float and array forms against each other, and the two users of each
solid (the analytic surface and the collision polish) against the solid."""

from __future__ import annotations

import numpy as np
import pytest
from tests.conftest import finite_difference_jacobian

from graspqp import Box, Cylinder, Ellipsoid, Sphere
from graspqp.geometry.polish import polish_box_distance
from graspqp.geometry.rotation import exp_so3
from graspqp.geometry.solids import BoxSolid, CylinderSolid, EllipsoidSolid, SphereSolid

RHO = 0.01

#: name -> (the analytic surface, its solid's description for messages)
SURFACES = {
    "sphere": Sphere(0.05, center=(0.01, -0.02, 0.1), fingertip_radius=RHO),
    "ellipsoid": Ellipsoid([0.03, 0.06, 0.09], center=(0.0, 0.0, 0.1)),
    "box": Box([0.06, 0.10, 0.16], RHO, center=(0.01, -0.02, 0.03)),
    "cylinder": Cylinder(0.05, 0.2, RHO, center=(0.0, 0.0, 0.1)),
}
SOLID_TYPES = {"sphere": SphereSolid, "ellipsoid": EllipsoidSolid, "box": BoxSolid, "cylinder": CylinderSolid}


def _points(name: str, count: int, seed: int) -> np.ndarray:
    """Points inside and outside the solid, up to a few centimetres from it."""
    solid = SURFACES[name].solid
    rng = np.random.default_rng(seed)
    reach = solid.half_extents + 0.05
    return solid.center + rng.uniform(-reach, reach, size=(count, 3))


def _clear_of_seams(name: str, points: np.ndarray, margin: float = 1e-4) -> np.ndarray:
    """The points whose neighbourhood of size ``margin`` holds no seam of the distance field
    (face/edge boundaries, the medial set inside, the centre)."""
    solid = SURFACES[name].solid
    offset = points - solid.center
    distance = solid.signed_distance(points)
    keep = np.abs(distance) > margin
    if name == "box":
        excess = np.abs(offset) - solid.half_extents
        keep &= np.all(np.abs(excess) > margin, axis=1)
        inside = distance < 0
        depth = np.sort(-excess, axis=1)
        keep &= ~inside | (depth[:, 1] - depth[:, 0] > margin)  # a unique nearest face
    if name == "cylinder":
        gap_r = np.hypot(offset[:, 0], offset[:, 1]) - solid.radius
        gap_z = np.abs(offset[:, 2]) - solid.half_height
        keep &= (np.abs(gap_r) > margin) & (np.abs(gap_z) > margin)
        keep &= (distance > 0) | (np.abs(gap_r - gap_z) > margin)
        keep &= np.hypot(offset[:, 0], offset[:, 1]) > 0.01  # the axis: curvature 1/r blows up
    if name == "ellipsoid":
        keep &= distance > 0  # inside, the medial set is a whole disc
    if name == "sphere":
        keep &= np.linalg.norm(offset, axis=1) > 0.01  # the centre: curvature 1/r blows up
    return points[keep]


def test_surfaces_are_built_on_their_solids():
    for name, surface in SURFACES.items():
        assert isinstance(surface.solid, SOLID_TYPES[name])


@pytest.mark.parametrize("name", SURFACES)
def test_closest_point_distance_and_normal_are_consistent(name):
    solid = SURFACES[name].solid
    points = _points(name, 600, 1)
    distance, normal, closest = solid.nearest_points(points)
    assert np.any(distance < 0) and np.any(distance > 0)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(closest + distance[:, None] * normal, points, atol=1e-12)
    np.testing.assert_allclose(solid.signed_distance(closest), 0.0, atol=1e-12)


@pytest.mark.parametrize("name", SURFACES)
def test_closest_point_is_no_farther_than_any_boundary_sample(name):
    surface = SURFACES[name]
    solid = surface.solid
    boundary = surface.query(surface.sample(8000, rng=2)).contact  # points of the solid's boundary
    points = _points(name, 150, 3)
    brute = np.min(np.linalg.norm(points[:, None, :] - boundary[None], axis=2), axis=1)
    assert np.all(np.abs(solid.signed_distance(points)) <= brute + 1e-12)
    outside = points[solid.signed_distance(points) > 0]
    for x in outside:
        p = np.array(solid.closest_point(tuple(x)))
        assert np.linalg.norm(x - p) == pytest.approx(solid.signed_distance(x[None])[0], abs=1e-12)


@pytest.mark.parametrize("name", SURFACES)
def test_normal_is_the_gradient_of_the_signed_distance(name):
    solid = SURFACES[name].solid
    points = _clear_of_seams(name, _points(name, 300, 4))
    assert points.shape[0] > 50
    normals = solid.nearest_points(points)[1]
    for x, n in zip(points, normals):
        gradient = finite_difference_jacobian(lambda y: solid.signed_distance(y[None]), x)[0]
        np.testing.assert_allclose(gradient, n, atol=1e-8)


@pytest.mark.parametrize("name", SURFACES)
def test_hessian_is_the_jacobian_of_the_normal(name):
    solid = SURFACES[name].solid
    points = _clear_of_seams(name, _points(name, 300, 5))
    assert points.shape[0] > 50
    hessians = solid.hessian(points)
    normals = solid.nearest_points(points)[1]
    for x, n, H in zip(points, normals, hessians):
        numeric = finite_difference_jacobian(lambda y: solid.nearest_points(y[None])[1][0], x, eps=1e-7)
        np.testing.assert_allclose(H, numeric, atol=1e-5 * max(1.0, np.abs(H).max()))
        np.testing.assert_allclose(H, H.T, atol=1e-12)
        np.testing.assert_allclose(H @ n, 0.0, atol=1e-9)


@pytest.mark.parametrize("name", SURFACES)
def test_float_and_array_forms_agree(name):
    """Sphere, box and cylinder: the array form loops over the float one (identical answers).
    Ellipsoid: the float form is the vectorized Newton iteration on one point, which may stop
    an iteration earlier than on a batch (answers equal to rounding)."""
    solid = SURFACES[name].solid
    points = _points(name, 200, 6)
    distance, normal, closest = solid.nearest_points(points)
    hessians = solid.hessian_points(points, closest, distance, normal)
    singles = [solid.nearest(tuple(x)) for x in points.tolist()]
    single_hessians = np.array([solid.hessian_at(tuple(x), p, d, n) for x, (d, n, p) in zip(points.tolist(), singles)])
    tolerance = 1e-14 if name == "ellipsoid" else 0.0
    np.testing.assert_allclose([d for d, _, _ in singles], distance, rtol=0, atol=tolerance)
    np.testing.assert_allclose([n for _, n, _ in singles], normal, rtol=0, atol=tolerance)
    np.testing.assert_allclose([p for _, _, p in singles], closest, rtol=0, atol=tolerance)
    np.testing.assert_allclose(single_hessians, hessians.reshape(-1, 9), rtol=0, atol=1e3 * tolerance)


@pytest.mark.parametrize("name", SURFACES)
def test_surface_answers_are_the_solids_at_distance_rho(name):
    """One geometry, two users: the surface's contact, normal and distance are the solid's,
    and its curvature is the tangent part of the solid's Hessian at the fingertip centre."""
    surface = SURFACES[name]
    solid, rho = surface.solid, surface.fingertip_radius
    points = _points(name, 300, 7)
    query = surface.query(points)
    distance, normal, closest = solid.nearest_points(points)
    np.testing.assert_array_equal(query.contact, closest)
    np.testing.assert_array_equal(query.normal, normal)
    np.testing.assert_allclose(query.distance, distance - rho, atol=1e-15)
    H = solid.hessian(query.point)
    np.testing.assert_allclose(query.tangents @ query.curvature @ np.swapaxes(query.tangents, 1, 2),
                               H, atol=1e-9 * max(1.0, np.abs(H).max()))


@pytest.mark.parametrize("name", SURFACES)
def test_polished_box_distance_is_the_least_distance_over_the_box(name):
    """The collision polish finds min over the box of the solid's distance: no grid point of
    the box surface is nearer, and the nearest grid point is within the grid's resolution."""
    solid = SURFACES[name].solid
    rng = np.random.default_rng(8)
    half = np.array([0.01, 0.02, 0.005])
    grid = np.linspace(-1.0, 1.0, 41)
    u, v = np.meshgrid(grid, grid)
    faces = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            local = np.zeros((u.size, 3))
            others = [a for a in range(3) if a != axis]
            local[:, others[0]], local[:, others[1]] = u.ravel(), v.ravel()
            local[:, axis] = sign
            faces.append(local)
    surface_grid = np.concatenate(faces) * half
    spacing = 2.0 * half.max() / 40
    checked = 0
    for _ in range(12):
        rotation = exp_so3(rng.normal(size=3))
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        translation = solid.center + direction * (solid.half_extents.max() + rng.uniform(0.03, 0.06))
        result = polish_box_distance(solid, rotation, translation, half, translation)
        if result is None:
            continue
        d, body_point, object_point = result
        world = translation + surface_grid @ rotation.T
        best = float(np.min(solid.signed_distance(world)))
        assert d <= best + 1e-12
        assert d >= best - spacing
        assert np.linalg.norm(body_point - object_point) == pytest.approx(d, abs=1e-12)
        assert solid.signed_distance(object_point[None])[0] == pytest.approx(0.0, abs=1e-12)
        checked += 1
    assert checked >= 8


@pytest.mark.parametrize(
    "make, fragment",
    [
        (lambda: SphereSolid(0.0), "radius"),
        (lambda: EllipsoidSolid([1.0, 0.0, 2.0]), "semi_axes"),
        (lambda: BoxSolid([0.1, -0.1, 0.1]), "extents"),
        (lambda: CylinderSolid(0.05, 0.0), "height"),
        (lambda: SphereSolid(1.0, center=(0.0, 0.0)), "center"),
    ],
)
def test_bad_solid_parameters(make, fragment):
    from graspqp import InvalidInputError

    with pytest.raises(InvalidInputError, match=fragment):
        make()
