r"""Edge-on-edge collision rows of a box near a convex piece: a box edge crossing a piece edge.

The corner rows (:mod:`graspqp.limits.mesh_rows`) keep every box corner out of a piece, and the
closest pair keeps the current witness out; neither sees a box edge that sweeps into a sharp
edge of the piece between two corners that stay outside (two boxes crossing edge on edge, as
a link across the rim of a box-shaped object). This module gives such an edge its own row.

For a box edge P(t) = P₀ + t u and a piece edge Q(s) = Q₀ + s v (0 < s < 1) whose faces have
outward normals n₁, n₂, let a = ±(u × v)/|u × v|, oriented so that a lies in the edge's normal
cone (a = α n₁ + β n₂, α, β ≥ 0). Then a is an outward normal of the piece at Q(s) and the
box edge lies in the plane a·x = a·P₀ (a ⊥ u), so

    e = a·(P(t*) − Q(s*))  ≤  signed distance of the edge's line to the piece,

with (t*, s*) the lines' closest points. When e > 0 it is exact: P(t*) − Q(s*) = e a with a
in the normal cone of the piece at Q(s*), so Q(s*) is the point of the piece nearest P(t*),
and no other point of the line is nearer (the distance's gradient a is ⊥ u); at most one
piece edge qualifies. When e ≤ 0 the plane a·x = a·P₀ cuts the piece but the edge need not
(it may pass outside another face), so such a pair counts only if P(t*) is inside the piece
(every face-plane value ≤ 0) and e is no deeper than the closest pair's distance d (less 1 µm, EPA's accuracy; the
box's own signed distance, a lower bound of every point's). Per box edge the largest e over
the piece edges with 0 < t*, s* < 1, a in the cone and those conditions is its row, point
P(t*), normal a, when it is below the detection distance, below both its corners'
face-plane values by 1 nm (else a corner row is as tight: nothing new) and not the
closest pair's own witness. Edges between coplanar faces (n₁·n₂ ≥ 1 − 1e-9) are not edges
of the solid and are left out. The search over (box edge, piece edge) pairs is a numba
kernel with a numpy twin (:mod:`graspqp.limits.edge_kernels`), one kernel call per box for all
its pieces, whose edges are kept flat in blocks of nearby edges (a median split along the
widest axis, at most BLOCK edges each); the same method serves the array path and the
Proximity path, so both give the same rows.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from .._jit import compiled
from .edge_kernels import (BOX_EDGES, HELPERS, ROW_HELPERS, edge_candidates_kernel, edge_candidates_numpy,
                           edge_rows_kernel)

__all__ = ["BOX_EDGES", "PieceEdges"]

Array = NDArray[np.float64]


#: Coplanar faces: their shared edge is not an edge of the solid.
_FLAT = 1.0 - 1e-9
#: An edge row must be nearer than both its corners' rows by this much (m), so a box edge lying
#: level with a face (its corners' values equal up to rounding) adds nothing.
_NEARER = 1e-9
#: Each box edge's two corners (columns of :data:`BOX_EDGES`, contiguous for fancy indexing).
_EDGE_FIRST, _EDGE_SECOND = np.ascontiguousarray(BOX_EDGES[:, 0]), np.ascontiguousarray(BOX_EDGES[:, 1])
#: Most edges per block of nearby edges (the kernel skips a whole block whose ball misses the box's).
BLOCK = 16


class PieceEdges:
    """The sharp edges of convex pieces, each with its two faces' outward normals.

    Args:
        pieces: per piece (vertices (V, 3), triangles (F, 3)) of a closed convex hull with
            outward (counter-clockwise) triangles.
        planes: per piece its face planes (normals (F, 3), offsets (F,)): {x : n·x ≤ b}.
        compile: use the numba kernel when numba is available (else the numpy twin).
    """

    def __init__(self, pieces: Sequence[tuple[Array, NDArray[np.int64]]],
                 planes: Sequence[tuple[Array, Array]], compile: bool = True) -> None:
        self.planes = [(np.ascontiguousarray(n), np.ascontiguousarray(b)) for n, b in planes]
        self._kernel = compiled(edge_candidates_kernel, HELPERS) if compile else None
        self._rows_kernel = compiled(edge_rows_kernel, ROW_HELPERS) if compile else None
        self.start: list[Array] = []
        self.direction: list[Array] = []
        self.normals: list[tuple[Array, Array]] = []
        for vertices, faces in pieces:
            corners = vertices[faces]
            normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
            normal /= np.linalg.norm(normal, axis=1, keepdims=True)
            half_edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
            owner = np.tile(np.arange(faces.shape[0]), 3)
            key = np.sort(half_edges, axis=1)
            order = np.lexsort((key[:, 1], key[:, 0]))
            key, owner = key[order], owner[order]
            # A closed hull: each edge has exactly two half-edges, adjacent after sorting.
            first, second = key[0::2], key[1::2]
            paired = np.all(first == second, axis=1)
            n1, n2 = normal[owner[0::2][paired]], normal[owner[1::2][paired]]
            sharp = np.einsum("ij,ij->i", n1, n2) < _FLAT
            ends = first[paired][sharp]
            self.start.append(np.ascontiguousarray(vertices[ends[:, 0]]))
            self.direction.append(np.ascontiguousarray(vertices[ends[:, 1]] - vertices[ends[:, 0]]))
            self.normals.append((np.ascontiguousarray(n1[sharp]), np.ascontiguousarray(n2[sharp])))
        self._flat = _blocked_edges(self.start, self.direction, self.normals, self.planes)

    @property
    def compiled(self) -> bool:
        """Whether the numba kernel is in use."""
        return self._kernel is not None

    def edge_rows(self, corners: Array, corner_values: Array, pair_distance: float, witness: Array, piece: int,
                  within: float) -> tuple[NDArray[np.int64], Array, Array, Array]:
        """The edge rows of one box (``corners`` (8, 3)) on one piece (:meth:`edge_rows_of_pieces`).

        Returns:
            (box edge indices (m,), values e (m,), points P(t*) (m, 3), normals a (m, 3)),
            in box-edge order.
        """
        _, edges, value, point, normal = self.edge_rows_of_pieces(
            corners, corner_values[None], np.array([pair_distance], dtype=float), witness[None],
            np.array([piece], dtype=np.int64), within)
        return edges, value, point, normal

    def edge_rows_of_pieces(self, corners: Array, corner_values: Array, pair_distance: Array, witness: Array,
                            pieces: NDArray[np.int64], within: float | Array
                            ) -> tuple[NDArray[np.int64], NDArray[np.int64], Array, Array, Array]:
        """The edge rows of one box (``corners`` (8, 3)) on P pieces, in one kernel call (module docstring).

        Args:
            corner_values: (P, 8) the corners' face-plane values on each piece (a value ≥
                ``within`` need only be known to be ≥ ``within``).
            pair_distance: (P,) d, the box's closest-pair signed distance to each piece.
            witness: (P, 3) the closest pair's point on the box.
            pieces: (P,) the piece indices.
            within: the rows' threshold, one for all pieces or (P,) one per piece.

        Returns:
            (positions p in ``pieces`` (m,), box edge indices (m,), values e (m,), points P(t*)
            (m, 3), normals a (m, 3)), piece by piece in the given order, each in box-edge order.
        """
        count = len(pieces)
        if self._rows_kernel is not None:  # the same rows, the glue below in the kernel too
            return self._compiled_rows(corners, corner_values, pair_distance, witness, pieces, within)
        limit = (np.full(count, within) if np.ndim(within) == 0 else np.asarray(within, dtype=np.float64))[:, None]
        # A row needs e below the detection distance and below both corners' values by 1 nm.
        nearer = np.minimum(corner_values[:, _EDGE_FIRST], corner_values[:, _EDGE_SECOND])
        bound = np.maximum(np.minimum(nearer, limit), 0.0) + 1e-9
        corners = np.ascontiguousarray(corners)
        if self._kernel is None:
            found = [edge_candidates_numpy(corners, bound[p], self.start[piece], self.direction[piece],
                                           *self.normals[piece], float(pair_distance[p]), *self.planes[piece])
                     for p, piece in enumerate(pieces.tolist())]
            value = np.array([f[0] for f in found]).reshape(count, 12)
            point, normal = (np.array([f[i] for f in found]).reshape(count, 12, 3) for i in (1, 2))
        else:
            value, point, normal = np.full((count, 12), -np.inf), np.zeros((count, 12, 3)), np.zeros((count, 12, 3))
            self._kernel(corners, bound, pieces, pair_distance, *self._flat, value, point, normal,
                         np.zeros((count, 12), dtype=np.int64))
        offset = point - witness[:, None]
        chosen = ((value > -np.inf) & (value < limit) & (value < nearer - _NEARER)
                  & (np.einsum("pkj,pkj->pk", offset, offset) >= 1e-18))
        position, edges = np.nonzero(chosen)
        return position, edges, value[position, edges], point[position, edges], normal[position, edges]

    def _compiled_rows(self, corners: Array, corner_values: Array, pair_distance: Array, witness: Array,
                       pieces: NDArray[np.int64], within: float | Array
                       ) -> tuple[NDArray[np.int64], NDArray[np.int64], Array, Array, Array]:
        """:meth:`edge_rows_of_pieces` in one call of :func:`~graspqp.limits.edge_kernels.edge_rows_kernel`."""
        count = len(pieces)
        limit = np.full(count, within) if np.ndim(within) == 0 else np.ascontiguousarray(within, dtype=np.float64)
        value = np.full((count, 12), -np.inf)
        point, normal = np.empty((count, 12, 3)), np.empty((count, 12, 3))
        position, edges = np.empty(12 * count, dtype=np.int64), np.empty(12 * count, dtype=np.int64)
        out_value, out_point, out_normal = np.empty(12 * count), np.empty((12 * count, 3)), np.empty((12 * count, 3))
        rows = self._rows_kernel(np.ascontiguousarray(corners), np.ascontiguousarray(corner_values),
                                 np.ascontiguousarray(pieces, dtype=np.int64), np.ascontiguousarray(pair_distance),
                                 np.ascontiguousarray(witness), limit, _NEARER, *self._flat,
                                 np.empty((count, 12)), value, point, normal, np.zeros((count, 12), dtype=np.int64),
                                 position, edges, out_value, out_point, out_normal)
        return position[:rows], edges[:rows], out_value[:rows], out_point[:rows], out_normal[:rows]


def _blocked_edges(start: list[Array], direction: list[Array], normals: list[tuple[Array, Array]],
                   planes: list[tuple[Array, Array]]) -> tuple[Array, ...]:
    """Every piece's edges and planes stored flat, the edges in blocks of nearby edges.

    Returns the kernel's arguments (``edge_candidates_kernel``: piece_blocks, block_first,
    block_centre, block_radius, start, direction, n1, n2, original, plane_first, normals,
    offsets). A block's ball holds each of its edges' balls (middle, half length), grown by
    1e-9 relative and 1e-12 m so that rounding never skips an edge the edge's own test keeps.
    """
    piece_blocks, block_first, centres, radii, order_of = [0], [0], [], [], []
    flat = 0
    for first, span in zip(start, direction):
        middle, half = first + span / 2.0, np.linalg.norm(span, axis=1) / 2.0
        order = []
        for block in _spatial_blocks(middle, np.arange(len(first))):
            centre = (middle[block].min(axis=0) + middle[block].max(axis=0)) / 2.0
            reach = np.max(np.linalg.norm(middle[block] - centre, axis=1) + half[block])
            centres.append(centre)
            radii.append(reach * (1.0 + 1e-9) + 1e-12)
            order.append(block)
            flat += len(block)
            block_first.append(flat)
        piece_blocks.append(len(centres))
        order_of.append(np.concatenate(order) if order else np.zeros(0, dtype=np.int64))
    gathered = [np.ascontiguousarray(np.concatenate([rows[order] for rows, order in zip(table, order_of)]).reshape(-1, 3))
                for table in (start, direction, [n[0] for n in normals], [n[1] for n in normals])]
    plane_first = np.cumsum([0] + [len(b) for _, b in planes])
    return (np.array(piece_blocks, dtype=np.int64), np.array(block_first, dtype=np.int64),
            np.array(centres, dtype=float).reshape(-1, 3), np.array(radii, dtype=float), *gathered,
            np.concatenate(order_of).astype(np.int64), plane_first.astype(np.int64),
            np.ascontiguousarray(np.concatenate([n for n, _ in planes])), np.ascontiguousarray(np.concatenate([b for _, b in planes])))


def _spatial_blocks(points: Array, indices: NDArray[np.int64]) -> list[NDArray[np.int64]]:
    """``indices`` split at the median along the widest axis until each part has ≤ BLOCK points."""
    if len(indices) <= BLOCK:
        return [indices] if len(indices) else []
    chosen = points[indices]
    axis = int(np.argmax(chosen.max(axis=0) - chosen.min(axis=0)))
    order = indices[np.argsort(chosen[:, axis], kind="stable")]
    return _spatial_blocks(points, order[: len(order) // 2]) + _spatial_blocks(points, order[len(order) // 2:])
