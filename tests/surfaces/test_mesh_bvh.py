"""The offset mesh's compiled closest-point search against its Python (FCL) twin (bit for bit), and the fallback.

Recorded inputs: the fingertip centres of the gripper at 30 configurations of refined
trajectories on the bundled mustard bottle (``tests/limits/data/mustard_configurations.npz``),
points around the surface, on it and inside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspqp._jit import JIT_SWITCH, numba_enabled
from graspqp.geometry.triangles import closest_on_triangle
from graspqp.hands import TwoFingerGripper
from graspqp.surfaces import Box
from graspqp.surfaces.load import load_surface
from graspqp.surfaces.mesh_bvh import LEAF_SIZE, build_mesh_tree

CONFIGURATIONS = np.load(Path(__file__).parent.parent / "limits" / "data" / "mustard_configurations.npz")["configurations"]
needs_numba = pytest.mark.skipif(not numba_enabled(), reason="numba is not installed")
FIELDS = ("point", "contact", "normal", "tangent1", "tangent2", "curvature", "distance")


@pytest.fixture(scope="module")
def gripper() -> TwoFingerGripper:
    return TwoFingerGripper()


@pytest.fixture(scope="module")
def points(gripper) -> np.ndarray:
    surface = load_surface("mustard_bottle", fingertip_radius=gripper.fingertip_radius)
    rng = np.random.default_rng(0)
    on = surface.sample(60, rng=1)
    tips = gripper.fingertips(CONFIGURATIONS).reshape(-1, 3)
    around = on + rng.normal(scale=0.01, size=on.shape)
    inside = on - 1.5 * gripper.fingertip_radius * surface.query(on).normal  # past the mesh, inside
    return np.concatenate([tips, on, around, inside, surface.mesh.vertices[:20]])


def _fresh(gripper):
    return load_surface("mustard_bottle", fingertip_radius=gripper.fingertip_radius)


@needs_numba
def test_compiled_search_agrees_with_the_fcl_path(gripper, points):
    python = _fresh(gripper).query(points)
    surface = _fresh(gripper)
    assert surface.prefer_compiled()
    compiled = surface.query(points)
    # Bit for bit: unique nearest triangles are FCL's too, and ties are handed to FCL unless
    # every near triangle gives the same answer (then only the face id may differ).
    for name in FIELDS:
        np.testing.assert_array_equal(np.signbit(getattr(compiled, name)), np.signbit(getattr(python, name)))
        np.testing.assert_array_equal(getattr(compiled, name), getattr(python, name), err_msg=name)
    table = surface._face_table
    for i in np.flatnonzero(compiled.feature != python.feature):
        ours = closest_on_triangle(*points[i].tolist(), table[compiled.feature[i]].tolist())[:3]
        fcls = closest_on_triangle(*points[i].tolist(), table[python.feature[i]].tolist())[:3]
        assert ours == fcls
    stats = surface.stats
    assert stats["queries"] == len(points) and stats["compiled"] + stats["bvh"] == len(points)
    assert 0 < stats["compiled"] and 0 < stats["bvh"]  # both kinds among the recorded points


@needs_numba
def test_compiled_search_finds_the_exact_nearest_triangle(gripper, points):
    surface = _fresh(gripper)
    surface.prefer_compiled()
    answer = surface.query(points[:40])
    table = surface._face_table
    a, b, c = table[:, 0:3], table[:, 0:3] + table[:, 3:6], table[:, 0:3] + table[:, 6:9]
    mesh_gap = np.linalg.norm(points[:40] - answer.contact, axis=1)
    import trimesh

    _, brute, _ = trimesh.proximity.closest_point(trimesh.Trimesh(np.concatenate([a, b, c]),
                                                                  np.arange(3 * len(a)).reshape(3, -1).T), points[:40])
    np.testing.assert_allclose(mesh_gap, brute, atol=1e-12)


def test_without_numba_the_fcl_path_stays(monkeypatch, gripper, points):
    monkeypatch.setenv(JIT_SWITCH, "1")
    surface = _fresh(gripper)
    assert not surface.prefer_compiled()
    assert surface.query(points[:5]).point.shape == (5, 3)
    assert surface._kernel is None


def test_analytic_surfaces_have_no_compiled_search():
    assert Box((0.1, 0.1, 0.1), 0.01).prefer_compiled() is False


def test_tree_holds_every_face_once_and_boxes_nest(gripper):
    surface = _fresh(gripper)
    tree = build_mesh_tree(surface._face_table)
    faces = tree.leaf_faces[tree.leaf_faces >= 0]
    assert np.array_equal(np.sort(faces), np.arange(surface._face_table.shape[0]))
    assert len(tree.leaf_faces) == tree.first_leaf * LEAF_SIZE
    for node in range(1, tree.first_leaf):
        for child in (2 * node, 2 * node + 1):
            if np.isfinite(tree.lower[child]).all():
                assert np.all(tree.lower[node] <= tree.lower[child]) and np.all(tree.upper[node] >= tree.upper[child])
