"""Edge-on-edge collision rows: a link box edge crossing an edge of the object's hull.

Recorded case: the bundled cracker box, Barrett-like hand with three contacts, seed-0 settled
start 0 of ``benchmarks/three_contacts.py`` at step 302. With only the closest-pair and corner
rows, the next step tilted the f1 distal link's edge into the box's rounded rim (no corner
inside) and the link stayed up to 2.8 mm inside the scan for a dozen steps.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import graspqp as gq
from graspqp.hands import barrett_hand
from graspqp.hands.base import Body
from graspqp.limits import CollisionLimit, ObjectObstacle, default_limits
from graspqp.limits.piece_edges import BOX_EDGES, PieceEdges
from graspqp.limits.proximity import ProximityRows

#: The recorded pose (wrist position, rotation vector, spread and three flexions).
CRACKER_STEP_302 = np.array([-0.1368319769381332, 0.037032273852836806, 0.14724986799176534, 1.2260267430791687,
                             1.405327044131361, 1.1239284962713516, 1.3232556164011764, -0.5331332848962155,
                             0.19206684554262501, 0.6636448598933248])


def link_clearances(hand, exact: ObjectObstacle, configurations) -> list[float]:
    return [min(exact.distance(body) for body in hand.bodies(q) if body.kind != "fingertip") for q in configurations]


def test_box_edges_flip_one_corner_sign_each():
    assert BOX_EDGES.shape == (12, 2)
    flips = BOX_EDGES[:, 0] ^ BOX_EDGES[:, 1]
    assert sorted(flips.tolist()) == [1] * 4 + [2] * 4 + [4] * 4
    assert len({tuple(edge) for edge in BOX_EDGES.tolist()}) == 12


@pytest.mark.parametrize("edges", [False, True])
def test_recorded_cracker_box_edge_crossing(edges):
    """Without the edge rows the recorded step takes the link 0.3 mm into the scan (and
    later 2.8 mm); with them every step keeps all palm and link bodies clear."""
    hand = barrett_hand(3)
    surface = gq.load_surface("cracker_box", fingertip_radius=hand.fingertip_radius)
    limits = default_limits(hand, surface, table_height=0.0)
    collision = next(limit for limit in limits if isinstance(limit, CollisionLimit))
    if not edges:
        collision.obstacles[0]._mesh_rows.edges = None  # the rows before edge rows existed
    result = gq.refine(surface, CRACKER_STEP_302, "exact", hand=hand, limits=limits, max_steps=4)
    clearances = link_clearances(hand, ObjectObstacle(surface), result.configuration)
    if edges:
        assert min(clearances) > 0.0
    else:
        assert clearances[0] > 0.0 and min(clearances) < -2e-4


def crossing_link(offset: float) -> Body:
    """A 14 x 14 x 60 mm link across the cube's edge along y at x = z = 0.05: its long axis
    u = (−1, 0, 1)/√2 (⊥ the diagonal a = (1, 0, 1)/√2), its section turned so that one long
    edge faces the cube's edge, that edge ``offset`` from it along a (negative: into the cube)."""
    a = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
    u = np.array([-1.0, 0.0, 1.0]) / np.sqrt(2.0)
    y = np.array([0.0, 1.0, 0.0])
    rotation = np.column_stack([(a - y) / np.sqrt(2.0), (a + y) / np.sqrt(2.0), u])  # det +1
    centre = np.array([0.05, 0.0, 0.05]) + (offset + 0.007 * np.sqrt(2.0)) * a
    return Body("link", "link", "box", np.array([0.014, 0.014, 0.06]), rotation, centre)


@pytest.fixture(scope="module")
def cube() -> ObjectObstacle:
    return ObjectObstacle(trimesh.creation.box((0.1, 0.1, 0.1)), pieces=1)


def test_an_edge_crossing_a_cube_edge_gets_an_exact_row(cube):
    """A link crossing the cube's edge (no corner nearer): the facing edge (e8, corners 0-1)
    is the closest pair at ``offset`` (so no edge row of its own), the other long edges get
    rows at their exact distances along the diagonal (the side ones one half diagonal h√2
    farther, the far one 2h√2); rows_of agrees with proximities."""
    step = 0.007 * np.sqrt(2.0)
    for offset in (0.004, 0.001, -0.0005):
        body = crossing_link(offset)
        rows = cube.rows_of([body], 0.03)[0]
        edges = {label.split(":")[-1]: value for label, value in zip(rows.labels, rows.distance) if ":e" in label}
        assert rows.labels[0] == "link/object" and rows.distance[0] == pytest.approx(offset, abs=1e-9)
        expected = {"e9": offset + step, "e10": offset + step, "e11": offset + 2 * step}
        assert edges.keys() == expected.keys()
        for name, value in expected.items():
            assert edges[name] == pytest.approx(value, abs=1e-12)
        corners = rows.distance[[":c" in label for label in rows.labels]]
        assert np.all(corners > offset + 0.02)
        twin = ProximityRows.of(cube.proximities(body, 0.03))
        assert twin.labels == rows.labels
        np.testing.assert_allclose(twin.distance, rows.distance, rtol=0, atol=1e-12)
        np.testing.assert_allclose(twin.normal, rows.normal, rtol=0, atol=1e-12)


def test_a_link_lying_on_a_face_gets_no_edge_row(cube):
    """A link lying flat over the cube's top face: its corners are as near as its edges, so
    the rows are the closest pair and corners only."""
    flat = Body("link", "link", "box", np.array([0.014, 0.014, 0.014]), np.eye(3),
                np.array([0.0, 0.0, 0.05 + 0.007 + 0.002]))
    rows = cube.rows_of([flat], 0.03)[0]
    assert rows.labels[0] == "link/object" and len(rows) >= 5  # the pair, then corners
    assert not [label for label in rows.labels if ":e" in label]


def test_piece_edges_keep_only_sharp_edges():
    """A cube's hull triangles share 18 edges, 6 of them face diagonals (coplanar): 12 remain."""
    mesh = trimesh.creation.box((0.1, 0.1, 0.1))
    normals = mesh.face_normals
    planes = [(normals, np.einsum("ij,ij->i", normals, mesh.vertices[mesh.faces[:, 0]]))]
    edges = PieceEdges([(np.asarray(mesh.vertices), np.asarray(mesh.faces))], planes)
    assert edges.start[0].shape == (12, 3)
    np.testing.assert_allclose(np.sort(np.linalg.norm(edges.direction[0], axis=1)), np.full(12, 0.1))


def test_compiled_edge_candidates_match_the_numpy_twin():
    """The kernel and its twin on the recorded mustard gripper poses and the cracker box pose."""
    from graspqp._jit import numba_enabled
    from graspqp.hands import TwoFingerGripper
    from graspqp.limits.edge_kernels import edge_candidates_numpy
    from graspqp.surfaces.load import load_surface
    from pathlib import Path

    if not numba_enabled():
        pytest.skip("numba is not installed")
    gripper = TwoFingerGripper()
    obstacle = ObjectObstacle(load_surface("mustard_bottle", fingertip_radius=gripper.fingertip_radius))
    edges = obstacle._mesh_rows.edges
    assert edges.compiled
    configurations = np.load(Path(__file__).parent / "data" / "mustard_configurations.npz")["configurations"]
    compared = found = 0
    pieces = np.arange(obstacle.piece_count, dtype=np.int64)
    for q in configurations:
        for body in gripper.bodies(q):
            corners = body.vertices()
            values, _ = obstacle._planes.point_maxima(corners, pieces)
            nearer = np.minimum(values[:, BOX_EDGES[:, 0]], values[:, BOX_EDGES[:, 1]])
            bound = np.clip(np.minimum(nearer, 0.03), 0.0, None) + 1e-9
            for pair_distance in (0.002, -0.001):
                # One kernel call for every piece, as the rows call it, against the twin piece by piece.
                out = (np.full((len(pieces), 12), -np.inf), np.zeros((len(pieces), 12, 3)),
                       np.zeros((len(pieces), 12, 3)))
                edges._kernel(corners, bound, pieces, np.full(len(pieces), pair_distance), *edges._flat, *out,
                              np.zeros((len(pieces), 12), dtype=np.int64))
                for piece in pieces.tolist():
                    twin = edge_candidates_numpy(corners, bound[piece], edges.start[piece], edges.direction[piece],
                                                 *edges.normals[piece], pair_distance, *edges.planes[piece])
                    np.testing.assert_array_equal(np.isfinite(out[0][piece]), np.isfinite(twin[0]))
                    kept = np.isfinite(twin[0])
                    for mine, theirs in zip(out, twin):
                        np.testing.assert_allclose(mine[piece][kept], theirs[kept], rtol=0, atol=1e-12)
                    compared += 1
                    found += int(kept.sum())
    assert compared > 100 and found > 50


def test_the_fused_edge_rows_kernel_gives_the_numpy_glue_rows():
    """edge_rows_of_pieces through edge_rows_kernel (bounds, search, selection in one call) and
    through the numpy glue around the candidates kernel: the same rows, bit for bit, on the
    recorded mustard gripper poses (one threshold and one per piece, pairs apart and touching)."""
    from graspqp._jit import numba_enabled
    from graspqp.hands import TwoFingerGripper
    from graspqp.surfaces.load import load_surface
    from pathlib import Path

    if not numba_enabled():
        pytest.skip("numba is not installed")
    gripper = TwoFingerGripper()
    obstacle = ObjectObstacle(load_surface("mustard_bottle", fingertip_radius=gripper.fingertip_radius))
    fused = obstacle._mesh_rows.edges
    glue = object.__new__(PieceEdges)
    glue.__dict__.update(fused.__dict__, _rows_kernel=None)
    configurations = np.load(Path(__file__).parent / "data" / "mustard_configurations.npz")["configurations"]
    pieces = np.arange(obstacle.piece_count, dtype=np.int64)
    found = 0
    for q in configurations:
        for body in gripper.bodies(q):
            corners = body.vertices()
            values, _ = obstacle._planes.point_maxima(corners, pieces, 0.03)
            witness = corners[np.argmin(values, axis=1)]
            for pair_distance, within in ((0.002, 0.03), (-0.001, np.linspace(0.004, 0.03, len(pieces)))):
                arguments = (corners, values, np.full(len(pieces), pair_distance), witness, pieces, within)
                mine, theirs = fused.edge_rows_of_pieces(*arguments), glue.edge_rows_of_pieces(*arguments)
                for a, b in zip(mine, theirs):
                    np.testing.assert_array_equal(a, b)
                found += len(mine[0])
    assert found > 50


def test_the_fallback_gives_the_same_edge_rows(monkeypatch):
    """Without numba (GRASPQP_NO_JIT=1) the twin runs and the rows are the same."""
    from graspqp._jit import JIT_SWITCH

    surface = gq.load_surface("cracker_box", fingertip_radius=0.0125)
    hand = barrett_hand(3)
    compiled_obstacle = ObjectObstacle(surface)
    monkeypatch.setenv(JIT_SWITCH, "1")
    plain = ObjectObstacle(surface)
    assert not plain._mesh_rows.edges.compiled
    bodies = [body for body in hand.bodies(CRACKER_STEP_302) if body.kind != "fingertip"]
    first, second = compiled_obstacle.rows_of(bodies, 0.03), plain.rows_of(bodies, 0.03)
    assert any(":e" in label for rows in first for label in rows.labels)
    for a, b in zip(first, second):
        assert a.labels == b.labels
        np.testing.assert_allclose(a.distance, b.distance, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.point, b.point, rtol=0, atol=1e-12)


def test_rows_equal_the_rows_recorded_before_the_edge_search_was_batched():
    """The array and Proximity paths' rows (pairs, corners, edges) on recorded mustard and cracker box
    poses equal, bit for bit, those recorded at 4a3b48f (one edge kernel call per piece then); the
    numpy twins (no numba) to 1e-12."""
    from pathlib import Path

    from .recorded_edge_rows import recorded_rows

    recorded = np.load(Path(__file__).parent / "data" / "edge_rows_4a3b48f.npz")
    today = recorded_rows()
    assert today["labels"].tolist() == recorded["labels"].tolist()
    assert sum(":e" in label for label in today["labels"].tolist()) > 100
    from graspqp._jit import numba_enabled

    for key in ("distance", "point", "normal"):
        if numba_enabled():  # recorded with the kernels: bit for bit
            np.testing.assert_array_equal(today[key], recorded[key])
        else:  # the numpy twins agree with the kernels to 1e-12
            np.testing.assert_allclose(today[key], recorded[key], rtol=0, atol=1e-12)
