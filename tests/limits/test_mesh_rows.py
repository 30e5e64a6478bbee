"""The mesh obstacle's compiled collision-row kernels against their numpy twins, and the fallback.

Recorded inputs: palm and link poses at 30 configurations of refined gripper trajectories on
the bundled mustard bottle (``data/mustard_configurations.npz``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspqp.limits import CollisionLimit, ObjectObstacle, TablePlane
from graspqp._jit import JIT_SWITCH, compiled, numba_enabled
from graspqp.limits.piece_planes import PiecePlanes
from graspqp.limits.proximity import ProximityRows
from graspqp.limits.row_gather import gather_rows_kernel, gather_rows_numpy
from graspqp.surfaces import Cylinder

WITHIN = 0.03
CONFIGURATIONS = np.load(Path(__file__).parent / "data" / "mustard_configurations.npz")["configurations"]
needs_numba = pytest.mark.skipif(not numba_enabled(), reason="numba is not installed")


@pytest.fixture(scope="module")
def twin_planes(obstacle) -> PiecePlanes:
    return PiecePlanes(obstacle._planes.planes, [np.stack([lo, hi]) for lo, hi in zip(obstacle._planes.low,
                                                                                          obstacle._planes.high)],
                       compile=False)


def poses(gripper, q):
    bodies = gripper.bodies(q)
    return bodies, (np.array([b.translation for b in bodies]), np.array([b.rotation for b in bodies]),
                    np.array([b.size for b in bodies]) / 2.0, np.array([b.radius for b in bodies]),
                    np.array([b.vertices() for b in bodies]))


@needs_numba
def test_compiled_lower_bounds_and_maxima_match_the_numpy_twin(gripper, obstacle, twin_planes):
    planes = obstacle._planes
    assert planes.compiled and not twin_planes.compiled
    checked = 0
    for q in CONFIGURATIONS:
        bodies, (centres, rotations, halves, radii, corners) = poses(gripper, q)
        for b in range(len(bodies)):
            fast = planes.box_lower_bounds(centres[b], rotations[b], halves[b], float(radii[b]), WITHIN)
            slow = twin_planes.box_lower_bounds(centres[b], rotations[b], halves[b], float(radii[b]), WITHIN)
            np.testing.assert_array_equal(fast < WITHIN, slow < WITHIN)
            near = slow < WITHIN
            np.testing.assert_allclose(fast[near], slow[near], rtol=0, atol=1e-12)
            everything = np.arange(planes.count)
            values, normals = planes.point_maxima(corners[b], everything)
            twin_values, twin_normals = twin_planes.point_maxima(corners[b], everything)
            np.testing.assert_allclose(values, twin_values, rtol=0, atol=1e-12)
            np.testing.assert_allclose(normals, twin_normals, rtol=0, atol=1e-12)
            checked += int(near.sum())
        fast_sets, fast_values, fast_normals = planes.boxes_near_pieces(centres, rotations, halves, radii, corners,
                                                                        WITHIN)
        slow_sets, slow_values, slow_normals = twin_planes.boxes_near_pieces(centres, rotations, halves, radii,
                                                                             corners, WITHIN)
        assert fast_sets == slow_sets
        # Below the detection distance the kernel's maxima are exact; above it only known to be above.
        below = slow_values < WITHIN
        np.testing.assert_array_equal(fast_values < WITHIN, below)
        np.testing.assert_allclose(fast_values[below], slow_values[below], rtol=0, atol=1e-12)
        np.testing.assert_allclose(fast_normals[below], slow_normals[below], rtol=0, atol=1e-12)
    assert checked > 100  # the recorded poses do come near the bottle


@needs_numba
def test_compiled_gather_matches_the_numpy_twin():
    rng = np.random.default_rng(3)
    kernel = compiled(gather_rows_kernel)
    for count in (1, 3, 6):
        corners = rng.normal(size=(8, 3)) * 0.02
        values = rng.uniform(-0.01, 0.05, size=(count, 8))
        normals = rng.normal(size=(count, 8, 3))
        pair_distance = rng.uniform(0, 0.03, size=count)
        pair_point = corners[rng.integers(0, 8, size=count)]  # a witness at a corner: that corner is left out
        pair_normal = rng.normal(size=(count, 3))
        kept = rng.uniform(size=count) < 0.7
        arguments = (corners, values, normals, pair_distance, pair_point, pair_normal, kept, WITHIN)
        distance, point, normal, codes = gather_rows_numpy(*arguments)
        out = (np.empty(9 * count), np.empty((9 * count, 3)), np.empty((9 * count, 3)), np.empty(9 * count, np.int64))
        rows = kernel(*arguments, *out)
        np.testing.assert_array_equal(out[3][:rows], codes)
        np.testing.assert_allclose(out[0][:rows], distance, rtol=0, atol=1e-12)
        np.testing.assert_allclose(out[1][:rows], point, rtol=0, atol=1e-12)
        np.testing.assert_allclose(out[2][:rows], normal, rtol=0, atol=1e-12)


def assert_same_rows(first: list[ProximityRows], second: list[ProximityRows]) -> None:
    assert [rows.labels for rows in first] == [rows.labels for rows in second]
    for a, b in zip(first, second):
        np.testing.assert_allclose(a.distance, b.distance, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.point, b.point, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.normal, b.normal, rtol=0, atol=1e-12)


def test_array_rows_match_the_proximity_path(gripper, obstacle):
    """rows_of (arrays, kernels) gives what proximities_of (Proximity objects) gives."""
    found = 0
    for q in CONFIGURATIONS[::3]:
        bodies = gripper.bodies(q)
        rows = obstacle.rows_of(bodies, WITHIN)
        assert_same_rows(rows, [ProximityRows.of(p) for p in obstacle.proximities_of(bodies, WITHIN)])
        found += sum(len(r) for r in rows)
    assert found > 20


def test_fallback_without_numba_gives_the_same_rows(gripper, mustard, obstacle, monkeypatch):
    """With numba switched off (GRASPQP_NO_JIT=1) or not importable, the numpy twins run."""
    monkeypatch.setenv(JIT_SWITCH, "1")
    assert not numba_enabled() and compiled(gather_rows_kernel) is None
    plain = ObjectObstacle(mustard)
    assert not plain._planes.compiled
    monkeypatch.delenv(JIT_SWITCH)
    monkeypatch.setitem(__import__("sys").modules, "numba", None)  # import numba raises ImportError
    assert not numba_enabled() and compiled(gather_rows_kernel) is None
    for q in CONFIGURATIONS[::5]:
        bodies = gripper.bodies(q)
        assert_same_rows(plain.rows_of(bodies, WITHIN), obstacle.rows_of(bodies, WITHIN))


def test_collision_limit_rows_keep_their_order_on_a_primitive(gripper):
    """Analytic objects take the converted Proximity path: rows body by body, then obstacle."""
    roll = Cylinder(0.05, 0.20, gripper.fingertip_radius, center=(0.0, 0.0, 0.10))
    limit = CollisionLimit([ObjectObstacle(roll), TablePlane(0.0)])
    q = gripper.from_contacts((-0.0625, 0.0, 0.05), (0.0625, 0.0, 0.05), approach=(0.0, 0.0, -1.0))
    constraint = limit.compute(gripper, q)
    found = limit.proximities(gripper, q)
    assert constraint.rows > 0
    assert list(constraint.labels) == [f"collision:{p.label}" for _, p in found]
    np.testing.assert_array_equal(constraint.h, limit.gain * (np.array([p.distance for _, p in found])
                                                               - np.array([limit.safety_distance[b.kind] for b, _ in found])))
