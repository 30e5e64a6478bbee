"""Creases of the offset surface (graspqp.surfaces.creases). A fingertip in a V-groove: Surface.touching, the generalized equilibrium, and the loop."""

import numpy as np
import pytest
import trimesh

import graspqp as gq
from graspqp.surfaces.creases import cone_direction, crease_frames, crossed_crease, pocket_equilibrium
from graspqp.surfaces.offset import OffsetSurface

RHO = 0.005


def _notched_prism() -> trimesh.Trimesh:
    """A 0.1 m wide, 0.06 m deep block whose top is a 45° V (bottom at z = 0.03) along y: the
    normal (0, 0, 1) exists on its offset surface only in the groove's cone."""
    outline = [(-0.05, 0.0), (0.05, 0.0), (0.05, 0.08), (0.0, 0.03), (-0.05, 0.08)]
    caps = [(0, 1, 3), (1, 2, 3), (0, 3, 4)]
    count = len(outline)
    vertices = [(x, y, z) for y in (-0.03, 0.03) for x, z in outline]
    faces = [tuple(reversed(t)) for t in caps] + [tuple(i + count for i in t) for t in caps]
    for i in range(count):
        j = (i + 1) % count
        faces += [(i, j, j + count), (i, j + count, i + count)]
    mesh = trimesh.Trimesh(vertices, faces, process=True)
    mesh.fix_normals()
    return mesh


@pytest.fixture(scope="module")
def groove():
    return OffsetSurface(_notched_prism(), RHO)


def test_touching_finds_both_walls_in_the_groove(groove):
    centre = np.array([0.0, 0.0, 0.03 + RHO * np.sqrt(2.0)])
    contacts, normals = groove.touching(centre, 1e-6)
    expected = np.array([[1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]]) / np.sqrt(2.0)
    assert normals.shape == (2, 3)
    for normal in expected:
        assert np.min(np.linalg.norm(normals - normal, axis=1)) < 1e-9
    np.testing.assert_allclose(np.linalg.norm(contacts - centre, axis=1), RHO, atol=1e-9)
    # On the flat bottom only one normal.
    _, flat = groove.touching(np.array([0.02, 0.0, -RHO]), 1e-6)
    np.testing.assert_allclose(flat, [[0.0, 0.0, -1.0]], atol=1e-12)


def test_cone_direction_and_pocket_equilibrium():
    walls = np.array([[1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]]) / np.sqrt(2.0)
    up, support = cone_direction(walls, np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(up, [0.0, 0.0, 1.0], atol=1e-12)
    assert support.all()
    outside, support = cone_direction(walls, np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(outside, walls[0], atol=1e-12)
    assert support.tolist() == [True, False]
    points = np.array([[0.0, 0.0, 0.037], [0.0, 0.0, -RHO]])
    normals = np.array([walls[0], [0.0, 0.0, -1.0]])
    force, moment, chosen, _ = pocket_equilibrium(points, normals, [walls, None], 0.05)
    assert force < 1e-12 and moment < 1e-12
    # A tilted centre line is outside the one-sheet contact's reach: no equilibrium.
    force, moment, _, _ = pocket_equilibrium(points + [[0.02, 0, 0], [0, 0, 0]], normals, [walls, None], 0.05)
    assert max(force, moment) > 1e-3


#: A recorded chattering start on the bundled mustard bottle (sample(40, rng=1), trial 5).
MUSTARD_CHATTER = [[-0.03117560652164601, 0.04266419871742331, 0.026945674111564868],
                   [-0.011272817141581676, 0.0027031552909626342, -0.006989493773831963]]


def test_recorded_chattering_start_converges_at_a_crease():
    surface = gq.load_surface("mustard_bottle", fingertip_radius=0.01)
    start = np.array([MUSTARD_CHATTER])
    plain = gq.refine_batch(surface, start, "exact", closure=None, max_steps=600, step_rule="fixed")[0]
    assert not plain.converged and plain.force_error > 1e-4 and plain.status == "max_steps"
    result = gq.refine_batch(surface, start, "exact", max_steps=600, escapes=0)[0]
    assert result.status == "converged" and result.outcome.crease_contacts
    assert result.best.merit <= 1e-4 and result.best.step == result.steps
    held = result.outcome.crease_contacts[0]
    _, normals = surface.touching(result.points[held], 2e-4 * surface.characteristic_length)
    assert normals.shape[0] >= 2  # the fingertip really touches two faces there
    assert result.closure.is_force_closure


def test_crease_detection_and_frames():
    # A V-groove: sheets with normals tilted ±5° about x; a move of 0.1 mm cannot turn 10°.
    tilt = np.radians(5.0)
    n_a = np.array([0.0, np.sin(tilt), np.cos(tilt)])
    n_b = np.array([0.0, -np.sin(tilt), np.cos(tilt)])
    before, after = np.zeros(3), np.array([0.0, 1e-4, 0.0])
    assert crossed_crease(before, after, n_a, n_b, 0.01)
    assert not crossed_crease(before, np.array([0.0, 0.01, 0.0]), n_a, n_b, 0.01)  # 10 mm / ρ = 1 rad
    line, across, sliding = crease_frames(np.array([[0.0, 0.0, 1.0]]), n_a[None], n_b[None])
    np.testing.assert_allclose(np.abs(line[0]), [1.0, 0.0, 0.0], atol=1e-12)  # the groove runs along x
    np.testing.assert_allclose(np.cross([0.0, 0.0, 1.0], line[0]), across[0], atol=1e-12)
    assert sliding[0]
    _, _, at_end = crease_frames(n_a[None], n_a[None], n_b[None])
    assert not at_end[0]


def test_smooth_surfaces_touch_at_one_point():
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    contacts, normals = sphere.touching(np.array([0.06, 0.0, 0.0]), 1e-6)
    np.testing.assert_allclose(normals, [[1.0, 0.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(contacts, [[0.05, 0.0, 0.0]], atol=1e-12)
