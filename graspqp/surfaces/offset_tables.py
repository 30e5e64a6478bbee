"""The tables an :class:`~graspqp.surfaces.offset.OffsetSurface` query reads, built once per mesh.

Feature ids: faces 0..F−1, then edges F..F+E−1, then vertices F+E..F+E+V−1. Each feature
has a row of the *feature table*: its (pseudo)normal, its kind (how S_ρ curves over it:
flat K = 0, line K = (1/ρ)(I − ẽẽᵀ) about an axis ẽ, sphere K = I/ρ; see the offset
module's docstring for the rules) and its axis. Each face has a row of the *face table*
(one ``.tolist()`` per visited triangle; integers are exact in float64):

====== =====================================================================
0:12   a, b − a, c − a, |b − a|², (b − a)·(c − a), |c − a|² (point-triangle kernel)
12:15  unit normal
15:24  the walk's edge directions u (into the neighbour across each edge, in its plane)
24:30  feature ids of regions 1..6 (edges (v0 v1), (v1 v2), (v2 v0), vertices v0, v1, v2)
30:33  the faces across edges 0..2 (−1 boundary, −2 non-manifold)
33:36  the vertex ids
====== =====================================================================

Convex meshes also get, per vertex, unit directions to its neighbours and a face holding
each of those edges (the warm-start walk's vertex step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._linalg import cross, dot, norm
from ..errors import MeshError
from ..geometry.meshes import degenerate_faces, mesh_edges

__all__ = ["FLAT_ANGLE", "KIND_FLAT", "KIND_LINE", "KIND_SPHERE", "ROW_WIDTH", "OffsetTables", "build_offset_tables"]

Array = NDArray[np.float64]
Index = NDArray[np.int64]

#: Normals closer than this angle (radians) count as parallel: the edge or vertex is flat.
FLAT_ANGLE = 1e-6

#: Feature kinds: how S_rho curves over the feature.
KIND_FLAT = 0  # K = 0
KIND_LINE = 1  # K = (1/rho)(I - e eᵀ) in the tangent plane: a cylinder about axis e
KIND_SPHERE = 2  # K = I / rho

#: Width of a face row.
ROW_WIDTH = 36

# Walk tables larger than this many entries are not built (the walk then stops at vertices).
_WALK_TABLE_LIMIT = 20_000_000


@dataclass(frozen=True)
class OffsetTables:
    """Everything the scalar query reads (see the module docstring).

    Attributes:
        scale: the largest side of the mesh's bounding box (m).
        face_table: (F, 36) face rows.
        feature_table: (F + E + V, 7) rows (pseudonormal, kind, axis).
        reflex_edge_count: edges that are reflex or shared by more than two faces.
        vertex_dirs: (V, 3 W) unit directions to each vertex's neighbours, zero padded,
            or None (non-convex meshes, or too large).
        vertex_faces: (V, W) a face holding each of those edges, or None.
    """

    scale: float
    face_table: Array
    feature_table: Array
    reflex_edge_count: int
    vertex_dirs: Array | None
    vertex_faces: Index | None


@dataclass(frozen=True)
class _Adjacency:
    """Slots (f, k) = the directed edge (v_k, v_{k+1}) of face f, and the faces they join."""

    directed: Index  # (3F, 2)
    edges: Index  # (E, 2)
    edge_of_slot: Index  # (3F,)
    edge_use: Index  # (E,)
    slot_face: Index  # (3F,)
    slot_k: Index  # (3F,)
    first_slot_of_edge: Index  # (E,) the first slot (in slot order) using each edge
    pair: tuple[Index, Index]  # the two slots of each manifold edge
    across: Index  # (3F,) the face across each slot's edge: -1 boundary, -2 non-manifold


def _face_normals(vertices: Array, faces: Index, name: str | None) -> tuple[Array, float]:
    """Unit face normals and the mesh size, refusing zero-size meshes and degenerate triangles."""
    scale = float(np.max(np.ptp(vertices, axis=0)))
    if scale <= 0.0:
        raise MeshError("the mesh has zero size (all vertices coincide)", name)
    degenerate = degenerate_faces(vertices, faces)
    if np.any(degenerate):
        raise MeshError(
            f"the mesh has {int(degenerate.sum())} zero-area (degenerate) triangles, e.g. face "
            f"{int(np.argmax(degenerate))}; remove them with graspqp.repair_mesh(mesh)",
            name,
        )
    a = vertices[faces[:, 0]]
    area_normal = cross(vertices[faces[:, 1]] - a, vertices[faces[:, 2]] - a)
    return area_normal / norm(area_normal)[:, None], scale


def _adjacency(faces: Index) -> _Adjacency:
    face_count = faces.shape[0]
    table = mesh_edges(faces)
    edge_use = table.counts
    slot_face = np.repeat(np.arange(face_count), 3)
    order = np.argsort(table.edge_of_slot, kind="stable")
    first_slot = np.zeros(edge_use.shape[0], dtype=np.int64)
    np.cumsum(edge_use[:-1], out=first_slot[1:])
    manifold = edge_use == 2
    s0, s1 = order[first_slot[manifold]], order[first_slot[manifold] + 1]
    across = np.full(3 * face_count, -1, dtype=np.int64)
    across[s0] = slot_face[s1]
    across[s1] = slot_face[s0]
    across[edge_use[table.edge_of_slot] > 2] = -2
    return _Adjacency(table.directed, table.edges, table.edge_of_slot, edge_use, slot_face,
                      np.tile(np.arange(3), face_count), order[first_slot], (s0, s1), across)  # fmt: skip


def _sum_rows(index: Index, values: Array, count: int) -> Array:
    """(count, C) sums of the rows of ``values`` (M, C) grouped by ``index`` (M,)."""
    return np.stack([np.bincount(index, weights=values[:, j], minlength=count) for j in range(values.shape[1])], axis=1)


def _unit_rows(vectors: Array, fallback: Array) -> Array:
    """Normalize rows, replacing (near) zero rows by the matching ``fallback`` rows."""
    length = norm(vectors)
    small = length < 1e-300
    safe = np.where(small, 1.0, length)
    return np.where(small[:, None], fallback, vectors / safe[:, None])


def _edge_features(vertices: Array, faces: Index, normals: Array, adj: _Adjacency) -> tuple[Array, Array, Index]:
    """(E, 7) edge rows of the feature table, the (E,) reflex mask and a face holding each edge.

    Manifold edges are flat below FLAT_ANGLE between their normals, reflex when the
    neighbour's opposite vertex lies above the face's plane (both K = 0); boundary edges
    are half-cylinders; non-manifold edges count as flat and reflex.
    """
    edge_count = adj.edges.shape[0]
    edge_vector = vertices[adj.edges[:, 1]] - vertices[adj.edges[:, 0]]
    edge_dir = edge_vector / norm(edge_vector)[:, None]
    normal_sum = _sum_rows(adj.edge_of_slot, normals[adj.slot_face], edge_count)
    pseudonormal = _unit_rows(normal_sum, normals[adj.slot_face[adj.first_slot_of_edge]])
    s0, s1 = adj.pair
    f0, f1 = adj.slot_face[s0], adj.slot_face[s1]
    n0, n1 = normals[f0], normals[f1]
    angle = np.arctan2(norm(cross(n0, n1)), dot(n0, n1))
    opposite1 = vertices[faces[f1, (adj.slot_k[s1] + 2) % 3]]
    height = dot(n0, opposite1 - vertices[faces[f0, adj.slot_k[s0]]])
    flat = angle < FLAT_ANGLE
    reflex = ~flat & (height > 0.0)
    kind = np.full(edge_count, KIND_LINE, dtype=np.int64)  # boundary edges: half-cylinders
    manifold_ids = np.flatnonzero(adj.edge_use == 2)
    kind[manifold_ids[flat | reflex]] = KIND_FLAT
    kind[adj.edge_use > 2] = KIND_FLAT
    edge_reflex = np.zeros(edge_count, dtype=bool)
    edge_reflex[manifold_ids[reflex]] = True
    edge_reflex[adj.edge_use > 2] = True
    return np.column_stack([pseudonormal, kind, edge_dir]), edge_reflex, adj.slot_face[adj.first_slot_of_edge]


def _corner_angles(vertices: Array, faces: Index) -> Array:
    """(F, 3) interior angle of each triangle at each of its corners."""
    corner_angle = np.empty(faces.shape)
    for k in range(3):
        e1 = vertices[faces[:, (k + 1) % 3]] - vertices[faces[:, k]]
        e2 = vertices[faces[:, (k + 2) % 3]] - vertices[faces[:, k]]
        corner_angle[:, k] = np.arctan2(norm(cross(e1, e2)), dot(e1, e2))
    return corner_angle


def _vertex_features(vertices: Array, faces: Index, normals: Array, edges: Index, edge_reflex: Array) -> Array:
    """(V, 7) vertex rows of the feature table: angle-weighted pseudonormal, kind, axis.

    The kind follows the rank of the incident normals (3 sphere, 2 line about the null
    direction, 1 flat); a vertex on a reflex edge is a sphere only if its outer normal cone
    {d : d·(w − v) ≤ 0 for every neighbour w} has an interior (tested with ñ), else flat.
    """
    vertex_count, face_count = vertices.shape[0], faces.shape[0]
    corners = faces.reshape(-1)
    weights = (_corner_angles(vertices, faces)[:, :, None] * normals[:, None, :]).reshape(-1, 3)
    weighted = _sum_rows(corners, weights, vertex_count)
    products = (normals[:, :, None] * normals[:, None, :]).reshape(face_count, 9)
    outer = _sum_rows(corners, np.repeat(products, 3, axis=0), vertex_count).reshape(vertex_count, 3, 3)
    used = np.zeros(vertex_count, dtype=bool)
    used[corners] = True
    pseudonormal = _unit_rows(weighted, np.tile([0.0, 0.0, 1.0], (vertex_count, 1)))
    eigenvalues, eigenvectors = np.linalg.eigh(outer)
    top = np.maximum(eigenvalues[:, 2], 1e-300)
    rank = 1 + (eigenvalues[:, 1] > FLAT_ANGLE**2 * top) + (eigenvalues[:, 0] > FLAT_ANGLE**2 * top)
    vertex_reflex = np.zeros(vertex_count, dtype=bool)
    vertex_reflex[edges[edge_reflex].reshape(-1)] = True
    both = np.concatenate([edges, edges[:, ::-1]])
    toward = vertices[both[:, 1]] - vertices[both[:, 0]]
    along = dot(pseudonormal[both[:, 0]], toward) / norm(toward)
    cone_blocked = np.zeros(vertex_count, dtype=bool)
    cone_blocked[both[along >= -FLAT_ANGLE, 0]] = True
    kind = np.where(rank == 3, KIND_SPHERE, np.where(rank == 2, KIND_LINE, KIND_FLAT))
    kind = np.where(vertex_reflex, np.where(cone_blocked, KIND_FLAT, KIND_SPHERE), kind)
    kind[~used] = KIND_FLAT
    return np.column_stack([pseudonormal, kind, eigenvectors[:, :, 0]])  # axis: null direction (rank 2)


def _face_table(vertices: Array, faces: Index, normals: Array, adj: _Adjacency) -> Array:
    """(F, 36) face rows (see the module docstring)."""
    face_count, edge_count = faces.shape[0], adj.edges.shape[0]
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    ab, ac = b - a, c - a
    table = np.zeros((face_count, ROW_WIDTH))
    table[:, 0:3], table[:, 3:6], table[:, 6:9] = a, ab, ac
    table[:, 9], table[:, 10], table[:, 11] = dot(ab, ab), dot(ab, ac), dot(ac, ac)
    table[:, 12:15] = normals
    directed = adj.directed
    neighbour = adj.across.clip(min=0)
    into = cross(normals[neighbour], vertices[directed[:, 1]] - vertices[directed[:, 0]])
    # The neighbour's vertex not on this edge decides the sign of u.
    lone = (faces[neighbour] != directed[:, :1]) & (faces[neighbour] != directed[:, 1:])
    lone_vertex = vertices[faces[neighbour]][np.arange(3 * face_count), np.argmax(lone, axis=1)]
    sign = np.sign(dot(into, lone_vertex - vertices[directed[:, 0]]))
    into = _unit_rows(into * np.where(sign == 0, 1.0, sign)[:, None], np.zeros((3 * face_count, 3)))
    table[:, 15:24] = into.reshape(face_count, 9)
    table[:, 24:27] = face_count + adj.edge_of_slot.reshape(face_count, 3)
    table[:, 27:30] = face_count + edge_count + faces
    table[:, 30:33] = adj.across.reshape(face_count, 3)
    table[:, 33:36] = faces
    return table


def _walk_tables(vertices: Array, edges: Index, edge_face: Index) -> tuple[Array | None, Index | None]:
    """Per vertex: unit directions to each neighbour (zero padded) and a face holding each edge."""
    vertex_count = vertices.shape[0]
    both = np.concatenate([edges, edges[:, ::-1]])
    toward = vertices[both[:, 1]] - vertices[both[:, 0]]
    source = both[:, 0]
    order = np.argsort(source, kind="stable")
    degree = np.bincount(source, minlength=vertex_count)
    width = int(degree.max())
    if vertex_count * width > _WALK_TABLE_LIMIT:
        return None, None
    start = np.zeros(vertex_count, dtype=np.int64)
    np.cumsum(degree[:-1], out=start[1:])
    sorted_source = source[order]
    column = np.arange(order.size) - start[sorted_source]
    dirs = np.zeros((vertex_count, width, 3))
    dirs[sorted_source, column] = (toward / norm(toward)[:, None])[order]
    holders = np.zeros((vertex_count, width), dtype=np.int64)
    holders[sorted_source, column] = np.concatenate([edge_face, edge_face])[order]
    return dirs.reshape(vertex_count, 3 * width), holders


def build_offset_tables(vertices: Array, faces: Index, is_convex: bool, name: str | None = None) -> OffsetTables:
    """The :class:`OffsetTables` of a mesh (walk tables only if ``is_convex``).

    Raises:
        MeshError: zero-size mesh or degenerate triangles (``name`` is the mesh's file).
    """
    normals, scale = _face_normals(vertices, faces, name)
    adj = _adjacency(faces)
    edge_rows, edge_reflex, edge_face = _edge_features(vertices, faces, normals, adj)
    vertex_rows = _vertex_features(vertices, faces, normals, adj.edges, edge_reflex)
    face_rows = np.zeros((faces.shape[0], 7))
    face_rows[:, :3] = normals
    dirs, holders = _walk_tables(vertices, adj.edges, edge_face) if is_convex else (None, None)
    return OffsetTables(scale, _face_table(vertices, faces, normals, adj), np.vstack([face_rows, edge_rows, vertex_rows]),
                        int(edge_reflex.sum()), dirs, holders)  # fmt: skip
