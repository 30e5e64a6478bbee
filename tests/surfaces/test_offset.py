"""OffsetSurface: agreement with the analytic offset shapes, the S_rho invariants, warm starts,
curvature categories, non-convex meshes and bad input."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.errors import GraspQPWarning, InvalidInputError, MeshError
from graspqp.surfaces import Box, Cylinder, OffsetSurface, Sphere, tangent_frame

RHO = 0.01
MESHES = Path(__file__).resolve().parents[2] / "meshes"
TIGHT = 1e-9


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0))


def _ambient(result) -> np.ndarray:
    """(N, 3, 3) shape operators T K Tᵀ: independent of the choice of tangents."""
    return result.tangents @ result.curvature @ np.swapaxes(result.tangents, 1, 2)


def _curvature_category(curvature: np.ndarray, rho: float) -> np.ndarray:
    """Number of eigenvalues equal to 1/rho: 0 face, 1 edge, 2 vertex (else -1)."""
    values = np.linalg.eigvalsh(curvature) * rho
    on = np.isclose(values, 1.0, atol=1e-9)
    off = np.isclose(values, 0.0, atol=1e-9)
    return np.where(np.all(on | off, axis=1), on.sum(axis=1), -1)


@pytest.fixture(scope="module")
def box() -> tuple[Box, OffsetSurface]:
    analytic = Box([0.06, 0.10, 0.16], RHO, center=[0.01, -0.02, 0.03])
    return analytic, OffsetSurface(analytic.to_mesh(), RHO)


@pytest.fixture(scope="module")
def cylinder() -> tuple[Cylinder, OffsetSurface, int]:
    sections = 64
    analytic = Cylinder(0.05, 0.2, RHO)
    return analytic, OffsetSurface(analytic.to_mesh(sections=sections), RHO), sections


@pytest.fixture(scope="module")
def icosphere() -> tuple[Sphere, OffsetSurface]:
    analytic = Sphere(0.05, fingertip_radius=RHO)
    return analytic, OffsetSurface(analytic.to_mesh(subdivisions=4), RHO)


@pytest.fixture(scope="module")
def mug() -> OffsetSurface:
    return OffsetSurface(trimesh.load(MESHES / "mug.stl"), RHO)


def _box_points(rng: np.random.Generator, count: int) -> np.ndarray:
    return rng.uniform(-0.15, 0.15, size=(count, 3))


# --------------------------------------------------------------------- analytic agreement


def test_box_mesh_agrees_with_analytic_box(box):
    """Points, contacts, normals, distances and curvature (hence face/edge/corner category)
    of the mesh box equal the analytic offset box, inside and outside."""
    analytic, mesh = box
    points = _box_points(np.random.default_rng(0), 3000)
    expected, got = analytic.query(points), mesh.query(points)
    assert np.any(expected.distance < -RHO)  # some inside points are covered
    for name in ("point", "contact", "normal", "distance"):
        np.testing.assert_allclose(getattr(got, name), getattr(expected, name), atol=TIGHT, err_msg=name)
    # Tangents may differ where the normal is axis-aligned (the tangent rule breaks ties by
    # rounding): compare the frame-free ambient shape operators T K Tᵀ instead.
    np.testing.assert_allclose(_ambient(got), _ambient(expected), atol=1e-7)
    categories = _curvature_category(got.curvature, RHO)
    assert set(np.unique(categories[expected.distance > 0])) == {0, 1, 2}


def test_cylinder_caps_agree_exactly(cylinder):
    """Above and below the caps, inside the polygon's inscribed circle, the faceted and the
    analytic cylinder have the same flat offset: exact agreement, curvature 0."""
    analytic, mesh, sections = cylinder
    rng = np.random.default_rng(1)
    radial = analytic.radius * np.cos(np.pi / sections) * np.sqrt(rng.random(500))
    angle = rng.uniform(0, 2 * np.pi, 500)
    height = rng.choice([-1.0, 1.0], 500) * rng.uniform(0.1001, 0.2, 500)
    points = np.stack([radial * np.cos(angle), radial * np.sin(angle), height], axis=1)
    expected, got = analytic.query(points), mesh.query(points)
    for name in ("point", "contact", "normal", "distance", "curvature"):
        np.testing.assert_allclose(getattr(got, name), getattr(expected, name), atol=TIGHT, err_msg=name)


def test_cylinder_everywhere_within_tessellation_bound(cylinder):
    """Everywhere else the 64-gon differs from the circle by at most
    delta = R (1 - cos(pi/n)) in position and pi/n in normal direction:
    the mesh's S_rho lies between the analytic S_rho and its inward offset by delta."""
    analytic, mesh, sections = cylinder
    delta = analytic.radius * (1 - np.cos(np.pi / sections))
    points = np.random.default_rng(2).uniform([-0.12, -0.12, -0.2], [0.12, 0.12, 0.2], size=(3000, 3))
    expected, got = analytic.query(points), mesh.query(points)
    assert np.all(np.abs(got.distance - expected.distance) <= delta + TIGHT)
    outside = expected.distance > 0
    assert np.all(_angle(got.normal, expected.normal)[outside] <= np.pi / sections + TIGHT)
    on_analytic = analytic.query(got.point[outside]).distance
    assert np.all(on_analytic <= TIGHT) and np.all(on_analytic >= -delta - TIGHT)


def test_cylinder_side_curvature_is_faceted(cylinder):
    """On the side the mesh's offset is flat over faces and a cylinder of radius rho about
    each vertical edge (the analytic one is 1/(R + rho) around): category 0 or 1, and for
    edges the zero-curvature direction is the axis z."""
    analytic, mesh, _ = cylinder
    rng = np.random.default_rng(3)
    angle = rng.uniform(0, 2 * np.pi, 800)
    points = np.stack([0.07 * np.cos(angle), 0.07 * np.sin(angle), rng.uniform(-0.09, 0.09, 800)], axis=1)
    got = mesh.query(points)
    categories = _curvature_category(got.curvature, RHO)
    assert set(np.unique(categories)) == {0, 1}
    edge = categories == 1
    values, vectors = np.linalg.eigh(got.curvature[edge])
    flat_direction = np.einsum("nij,nj->ni", got.tangents[edge], vectors[:, :, 0])
    np.testing.assert_allclose(np.abs(flat_direction[:, 2]), 1.0, atol=1e-9)


def test_icosphere_agrees_with_sphere_within_tessellation(icosphere):
    """With delta = R - min over faces of the centre-to-plane distance, and alpha the largest
    angle between a face normal and the direction of one of its vertices: the mesh solid lies
    between the balls of radius R - delta and R, so distances and S_rho radii agree within
    delta; the normal lies in the cone of the incident face normals, each within alpha of
    the contact's direction, so it is within alpha of the sphere's normal."""
    analytic, mesh = icosphere
    triangles = np.asarray(mesh.mesh.triangles)
    normals = np.asarray(mesh.mesh.face_normals)
    plane = np.abs(np.sum(normals * triangles[:, 0], axis=1))
    delta = analytic.radius - plane.min()
    directions = triangles / np.linalg.norm(triangles, axis=2, keepdims=True)
    alpha = np.arccos(np.clip(np.einsum("fj,fkj->fk", normals, directions), -1, 1)).max()
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(2000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    points = directions * rng.uniform(analytic.radius, 0.12, size=(2000, 1))
    expected, got = analytic.query(points), mesh.query(points)
    assert np.all(np.abs(got.distance - expected.distance) <= delta + TIGHT)
    radius = np.linalg.norm(got.point, axis=1)
    assert np.all(radius <= analytic.radius + RHO + TIGHT)
    assert np.all(radius >= analytic.radius + RHO - delta - TIGHT)
    assert np.all(_angle(got.normal, expected.normal) <= alpha + TIGHT)
    assert delta < 1e-3 and alpha < 0.05  # the bounds are meaningful, not vacuous


# --------------------------------------------------------------------- S_rho invariants


@pytest.mark.parametrize("name", ["box", "cylinder", "icosphere"])
def test_points_lie_on_offset_surface_convex(name, request):
    surface = request.getfixturevalue(name)[1]
    points = _box_points(np.random.default_rng(5), 1500)
    result = surface.query(points)
    np.testing.assert_allclose(surface.query(result.point).distance, 0.0, atol=TIGHT)
    np.testing.assert_allclose(np.linalg.norm(result.point - result.contact, axis=1), RHO, atol=TIGHT)


def test_points_lie_on_offset_surface_nonconvex(mug):
    """On a non-convex mesh p + rho n̂ is on S_rho for query points outside S_rho (from
    nearer, another part of the object may be closer than rho: see the module docs)."""
    low, high = mug.bounds
    points = np.random.default_rng(6).uniform(low - 0.02, high + 0.02, size=(600, 3))
    result = mug.query(points)
    outside = result.distance >= 0
    assert outside.sum() > 200
    np.testing.assert_allclose(mug.query(result.point[outside]).distance, 0.0, atol=TIGHT)


@pytest.mark.parametrize("name", ["box", "cylinder", "icosphere"])
def test_frames_orthonormal_right_handed_and_conventional(name, request):
    surface = request.getfixturevalue(name)[1]
    result = surface.query(_box_points(np.random.default_rng(7), 500))
    frame = result.frame
    np.testing.assert_allclose(np.swapaxes(frame, 1, 2) @ frame, np.broadcast_to(np.eye(3), frame.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(frame), 1.0, atol=1e-12)
    tangent1, tangent2 = tangent_frame(result.normal)  # the package-wide tangent rule
    np.testing.assert_allclose(result.tangent1, tangent1, atol=1e-12)
    np.testing.assert_allclose(result.tangent2, tangent2, atol=1e-12)
    np.testing.assert_allclose(result.curvature, np.swapaxes(result.curvature, 1, 2), atol=0)


def test_normal_points_from_contact_to_query_outside(icosphere):
    _, mesh = icosphere
    points = np.random.default_rng(8).normal(size=(300, 3)) * 0.1
    result = mesh.query(points)
    outside = result.distance > -RHO
    direction = points - result.contact
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    np.testing.assert_allclose(result.normal[outside], direction[outside], atol=1e-9)
    np.testing.assert_allclose(result.normal[~outside], -direction[~outside], atol=1e-9)


@pytest.mark.parametrize("name", ["box", "cylinder", "icosphere"])
def test_inside_points_negative_distance_outward_normal(name, request):
    analytic, mesh = request.getfixturevalue(name)[:2]
    rng = np.random.default_rng(9)
    low, high = np.asarray(mesh.mesh.bounds)
    candidates = rng.uniform(low, high, size=(3000, 3))
    inside = candidates[analytic.query(candidates).distance < -RHO - 1e-3]
    assert inside.shape[0] > 100
    result = mesh.query(inside)
    assert np.all(result.distance < -RHO)
    np.testing.assert_allclose(result.distance, -np.linalg.norm(inside - result.contact, axis=1) - RHO, atol=TIGHT)
    # Convex bodies: the outward normal at p points away from the interior point.
    assert np.all(np.sum(result.normal * (result.contact - inside), axis=1) > 0)


def test_inside_outside_of_nonconvex_mesh_matches_containment(mug):
    low, high = mug.bounds
    points = np.random.default_rng(10).uniform(low, high, size=(1500, 3))
    result = mug.query(points)
    clear = np.abs(result.distance + RHO) > 1e-3  # away from the surface, where ray tests are reliable
    inside = mug.mesh.contains(points[clear])
    assert inside.sum() > 20 and (~inside).sum() > 20
    np.testing.assert_array_equal(result.distance[clear] < -RHO, inside)
    assert np.all(np.isfinite(result.point)) and np.all(np.isfinite(result.curvature))


def test_on_surface_points_use_pseudonormal(box):
    analytic, mesh = box
    # Face centres of the box itself (distance 0 to the mesh): normal = face normal.
    points = analytic.center + np.array([[analytic.half_extents[0], 0.0, 0.0], [0.0, 0.0, -analytic.half_extents[2]]])
    result = mesh.query(points)
    np.testing.assert_allclose(result.normal, [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], atol=1e-12)
    np.testing.assert_allclose(result.distance, -RHO, atol=1e-12)


def test_mesh_distances_match_brute_force_on_nonconvex(mug):
    """Closest-point distances equal an independent brute force over every triangle
    (trimesh's point-triangle routine), including points close to the mesh."""
    low, high = mug.bounds
    rng = np.random.default_rng(11)
    points = np.vstack([rng.uniform(low - 0.02, high + 0.02, size=(30, 3)), mug.sample(10, rng=rng) - RHO * 0.99])
    result = mug.query(points)
    triangles = np.asarray(mug.mesh.triangles)
    for point, contact in zip(points, result.contact):
        closest = trimesh.triangles.closest_point(triangles, np.tile(point, (len(triangles), 1)))
        reference = np.min(np.linalg.norm(closest - point, axis=1))
        assert np.linalg.norm(point - contact) == pytest.approx(reference, abs=1e-12)


# --------------------------------------------------------------------- curvature categories


def test_cube_curvature_categories():
    half = 0.05
    mesh = OffsetSurface(trimesh.creation.box(extents=[2 * half] * 3), RHO)
    lift = 0.02
    faces = np.array([[half + lift, 0, 0], [0, -half - lift, 0], [0, 0, half + lift]])
    edges = np.array([[half, half, 0], [0, -half, half], [half, 0, -half]]) + lift * np.array(
        [[1, 1, 0], [0, -1, 1], [1, 0, -1]]
    ) / np.sqrt(2)
    corners = np.array([[half, half, half], [-half, half, -half]]) + lift * np.array([[1, 1, 1], [-1, 1, -1]]) / np.sqrt(3)
    for points, category in ((faces, 0), (edges, 1), (corners, 2)):
        result = mesh.query(points)
        np.testing.assert_array_equal(_curvature_category(result.curvature, RHO), category)
    np.testing.assert_allclose(mesh.query(corners).curvature, np.broadcast_to(np.eye(2) / RHO, (2, 2, 2)), atol=1e-12)
    # Edge: zero curvature along the edge direction.
    result = mesh.query(edges[:1])
    along = result.tangents[0].T @ np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(result.curvature[0] @ along, 0.0, atol=1e-12)
    # A face's diagonal is a flat edge: curvature 0 exactly over it.
    diagonal = np.array([[half + lift, 0.0, 0.0], [half + lift, 0.01, 0.01], [half + lift, -0.02, -0.02]])
    np.testing.assert_array_equal(_curvature_category(mesh.query(diagonal).curvature, RHO), 0)


def _l_prism() -> trimesh.Trimesh:
    """An L-shaped prism, 1 m tall, with one reflex edge along (1, 1, z)."""
    outline = np.array([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], dtype=float)
    count = len(outline)
    vertices = np.vstack([np.c_[outline, np.zeros(count)], np.c_[outline, np.ones(count)]])
    fan = [(0, i, i + 1) for i in range(1, count - 1)]  # the L is star-shaped about (0, 0)
    faces = [(c + count, b + count, a + count)[::-1] for a, b, c in fan] + [(a, c, b) for a, b, c in fan]
    for i in range(count):
        j = (i + 1) % count
        faces += [(i, j, j + count), (i, j + count, i + count)]
    return trimesh.Trimesh(vertices, np.array(faces), process=False)


def test_reflex_edge_reports_zero_curvature():
    """Inside the L near its reflex edge the closest feature is that edge: it reports K = 0
    (S_rho has no smooth piece there) and a negative distance; outside near a convex edge
    the curvature is 1/rho across."""
    surface = OffsetSurface(_l_prism(), 0.1)
    assert surface.is_watertight and not surface.is_convex
    near_reflex = surface.query(np.array([[0.9, 0.9, 0.5]]))
    np.testing.assert_allclose(near_reflex.contact, [[1.0, 1.0, 0.5]], atol=1e-12)
    np.testing.assert_allclose(near_reflex.curvature, 0.0, atol=0)
    assert near_reflex.distance[0] == pytest.approx(-np.sqrt(0.02) - 0.1, abs=1e-12)
    tie = surface.query(np.array([[1.1, 1.1, 0.5]]))  # outside: equidistant from two faces
    assert tie.distance[0] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(tie.curvature, 0.0, atol=0)
    convex_edge = surface.query(np.array([[2.05, -0.05, 0.5]]))
    assert _curvature_category(convex_edge.curvature, 0.1)[0] == 1


# --------------------------------------------------------------------- warm starts


def _random_walk(surface: OffsetSurface, start: np.ndarray, steps: int, size: float, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    points = [start]
    for _ in range(steps):
        moved = points[-1] + rng.normal(size=start.shape) * size
        points.append(surface.query(moved).point)  # stay near S_rho, as the control loop does
    return points


@pytest.mark.parametrize("name", ["icosphere", "cylinder", "box", "mug"])
def test_warm_and_cold_queries_agree_on_random_walks(name, request):
    fixture = request.getfixturevalue(name)
    surface = fixture if isinstance(fixture, OffsetSurface) else fixture[1]
    start = surface.sample(3, rng=12)
    walk = _random_walk(surface, start, 150, 0.002, seed=13)
    hint = surface.query(walk[0]).feature
    before = dict(surface.stats)
    for points in walk[1:]:
        warm = surface.query(points, hint=hint)
        cold = surface.query(points)
        for field_name in ("point", "contact", "normal", "distance", "curvature"):
            np.testing.assert_allclose(getattr(warm, field_name), getattr(cold, field_name), atol=1e-12)
        hint = warm.feature
    used_warm = surface.stats["warm"] - before["warm"]
    if surface.is_convex:
        assert used_warm > 0.8 * 3 * 150  # the walk answered most queries itself
    else:
        assert used_warm == 0  # non-convex: the hint is not trusted


@settings(max_examples=60, deadline=None)
@given(
    face=st.integers(min_value=0, max_value=1279),
    direction=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 1e-3),
    distance=st.floats(1e-6, 0.05),
)
def test_warm_start_from_any_triangle_gives_the_cold_answer(face, direction, distance):
    """The certificate makes the hint safe: even a hint far from the answer (the walk moves
    or gives up) yields the same closest point, normal and distance as a cold query.

    (Curvature is compared in the random-walk test above: hypothesis likes exactly
    symmetric points, which sit on the boundary between a face's and an edge's regions,
    where S_rho's curvature jumps and either side's value is right. The normal's rounding
    grows like eps · size / gap, hence the 1 µm minimum gap here.)"""
    surface = _SMALL_SPHERE
    point = np.asarray(direction) / np.linalg.norm(direction) * (0.05 + distance)
    cold = surface.query(point)
    warm = surface.query(point, hint=[face])
    for name in ("point", "contact", "normal", "distance"):
        np.testing.assert_allclose(getattr(warm, name), getattr(cold, name), atol=1e-9, err_msg=name)


_SMALL_SPHERE = OffsetSurface(trimesh.creation.icosphere(subdivisions=3, radius=0.05), RHO)


def test_invalid_hints_are_ignored(icosphere):
    _, mesh = icosphere
    point = np.array([[0.0, 0.0, 0.07], [0.07, 0.0, 0.0]])
    cold = mesh.query(point)
    for hint in ([-5, 10**9], [0, 1, 2]):  # out of range, wrong length
        np.testing.assert_allclose(mesh.query(point, hint=hint).point, cold.point, atol=1e-12)


def test_bvh_answer_is_rechecked(monkeypatch, icosphere):
    """If FCL reported a wrong triangle, our own distance check catches it and the exact
    fallback answers correctly."""
    _, mesh = icosphere
    points = np.random.default_rng(14).normal(size=(20, 3)) * 0.08
    expected = mesh.query(points)

    import fcl

    real_distance = fcl.distance

    def wrong_distance(first, second, request, result):
        reported = real_distance(first, second, request, result)
        result.b1 = (result.b1 + 7) % len(mesh.mesh.faces)
        return reported

    monkeypatch.setattr(fcl, "distance", wrong_distance)
    before = mesh.stats["fallback"]
    got = mesh.query(points)
    assert mesh.stats["fallback"] - before == 20
    np.testing.assert_allclose(got.point, expected.point, atol=1e-12)


# --------------------------------------------------------------------- other geometry


def test_sample_lies_on_offset_surface(icosphere, mug):
    for surface in (icosphere[1], mug):
        points = surface.sample(300, rng=15)
        assert points.shape == (300, 3)
        np.testing.assert_allclose(surface.query(points).distance, 0.0, atol=TIGHT)
        np.testing.assert_array_equal(points, surface.sample(300, rng=15))
    assert icosphere[1].sample(0).shape == (0, 3)
    with pytest.raises(InvalidInputError):
        mug.sample(-1)


def test_bounds_centroid_and_length(box, mug):
    analytic, mesh = box
    np.testing.assert_allclose(mesh.bounds, analytic.bounds, atol=1e-12)
    np.testing.assert_allclose(mesh.centroid, analytic.center, atol=1e-12)
    assert mesh.characteristic_length == pytest.approx(analytic.characteristic_length, rel=1e-12)
    points = mug.sample(500, rng=16)
    assert np.all(points >= mug.bounds[0] - 1e-12) and np.all(points <= mug.bounds[1] + 1e-12)
    np.testing.assert_allclose(mug.centroid, mug.mesh.center_mass, atol=1e-12)


def test_pickle_round_trip(mug):
    copy = pickle.loads(pickle.dumps(mug))
    points = np.array([[0.1, 0.0, 0.05], [0.0, 0.0, 0.2]])
    np.testing.assert_allclose(copy.query(points).point, mug.query(points).point, atol=0)
    assert "faces=16372" in copy.describe()


# --------------------------------------------------------------------- bad input


@pytest.mark.parametrize("radius", [0.0, -0.01, float("nan"), float("inf"), "big"])
def test_bad_radius(radius):
    with pytest.raises(InvalidInputError, match="radius"):
        OffsetSurface(trimesh.creation.box(), radius)


@pytest.mark.parametrize("value", [None, [[0, 0, 0]], "meshes/mug.stl"])
def test_non_mesh_input(value):
    with pytest.raises(InvalidInputError, match="trimesh.Trimesh"):
        OffsetSurface(value, RHO)


def test_scene_input():
    with pytest.raises(MeshError, match="load_mesh"):
        OffsetSurface(trimesh.Scene([trimesh.creation.box()]), RHO)


def test_empty_mesh():
    with pytest.raises(MeshError, match="empty"):
        OffsetSurface(trimesh.Trimesh(), RHO)


def test_degenerate_faces_refused_with_advice():
    mesh = trimesh.creation.box()
    faces = np.vstack([mesh.faces, [[0, 0, 1]]])
    with pytest.raises(MeshError, match="repair_mesh"):
        OffsetSurface(trimesh.Trimesh(mesh.vertices, faces, process=False), RHO)


def test_inside_out_mesh_refused():
    mesh = trimesh.creation.box()
    with pytest.raises(MeshError, match="inside out"):
        OffsetSurface(trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False), RHO)


def test_open_mesh_warns_but_works():
    mesh = trimesh.creation.box()
    opened = trimesh.Trimesh(mesh.vertices, mesh.faces[2:], process=False)
    with pytest.warns(GraspQPWarning, match="not watertight"):
        surface = OffsetSurface(opened, RHO)
    result = surface.query(np.array([[2.0, 0.1, 0.2]]))
    assert np.isfinite(result.distance).all()


@pytest.mark.parametrize("points", [[[np.nan, 0, 0]], [[0, 0]], [[0, np.inf, 0]], "abc"])
def test_bad_points(points, box):
    with pytest.raises(InvalidInputError, match="points"):
        box[1].query(points)


def test_no_crash_on_nonconvex_mesh_far_and_near(mug):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rng = np.random.default_rng(17)
        near = mug.sample(200, rng=rng) + rng.normal(size=(200, 3)) * 1e-4
        far = rng.normal(size=(50, 3))
        on = np.asarray(mug.mesh.vertices[:50])
        for points in (near, far, on):
            result = mug.query(points)
            assert np.all(np.isfinite(result.point)) and np.all(np.isfinite(result.curvature))
            np.testing.assert_allclose(np.linalg.norm(result.normal, axis=1), 1.0, atol=1e-12)
