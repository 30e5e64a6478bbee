r"""The edge-on-edge candidates of a box on a convex piece: a compiled kernel and its numpy twin.

For each of the 12 edges k of a box, P(t) = P₀ + t u, and each sharp edge of the piece,
Q(s) = Q₀ + s v with outward face normals n₁, n₂ (:mod:`graspqp.limits.piece_edges`):

* pruned unless the piece edge's bounding box in the box's frame meets box edge k grown by
  bound[k] (a pair farther apart than that along an axis is farther apart than bound[k]);
* the lines' closest points, with w₀ = P₀ − Q₀, a = u·u, b = u·v, c = v·v, d = u·w₀, e = v·w₀:
  t* = (b e − c d)/(a c − b²), s* = (a e − b d)/(a c − b²), both strictly inside (0, 1)
  (within 1e-9), the lines not parallel (a c − b² > 1e-12 a c);
* the axis a = ±(u × v)/|u × v| with the sign of a·(n₁ + n₂), in the edge's normal cone
  (a = α n₁ + β n₂, α, β ≥ 0: a·n₁ − g a·n₂ ≥ 0 and a·n₂ − g a·n₁ ≥ 0 with g = n₁·n₂, within 1e-12);
* e = a·(P(t*) − Q(s*)); kept if e > 0, or if d − 1e-6 ≤ e ≤ 0 with P(t*) inside the piece
  (every face-plane value ≤ 0), d the closest pair's distance.

Per box edge: the largest e kept (ties: the first piece edge), with P(t*) and a; −∞ when none.
The twin does the same in numpy over the near pairs of one piece. The kernel (plain loops for
numba, only called compiled: :func:`graspqp._jit.compiled`) takes all of a box's pieces in one
call and adds tests that only skip pairs the tests above reject, so its answers are the
twin's: a piece edge whose ball misses the box's ball grown by the widest bound (as before
the blocks), and a block of nearby edges whose ball misses that ball or every box edge's
grown interval.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["BOX_EDGES", "HELPERS", "ROW_HELPERS", "edge_candidates_kernel", "edge_candidates_numpy", "edge_rows_kernel"]

Array = NDArray[np.float64]

#: The 12 edges of a box as pairs of corner indices (corners ordered as ``Body.vertices``:
#: index 4 sx + 2 sy + sz over the signs −1 → 0, +1 → 1), so each edge flips one sign.
BOX_EDGES = np.array([(i, i | bit) for bit in (4, 2, 1) for i in range(8) if not i & bit], dtype=np.int64)

_SIGNS = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=np.float64) * 2.0 - 1.0
#: Per box edge: its middle in units of the half sides, and 1 along its own axis (0 across).
EDGE_MIDDLE = (_SIGNS[BOX_EDGES[:, 0]] + _SIGNS[BOX_EDGES[:, 1]]) / 2.0
EDGE_ALONG = np.abs(_SIGNS[BOX_EDGES[:, 1]] - _SIGNS[BOX_EDGES[:, 0]]) / 2.0

#: FCL's penetration depths (EPA) are this accurate (m): an edge as deep as the pair still counts.
DEPTH_TOLERANCE = 1e-6
#: Closest points within this fraction of an edge's ends are corner (vertex) cases.
INTERIOR = 1e-9


def box_frame(corners: Array) -> tuple[Array, Array, Array]:
    """(centre (3,), axes (3, 3) as rows, half sides (3,)) of a box from its 8 corners."""
    centre = (corners[0] + corners[7]) / 2.0
    spans = corners[np.array([4, 2, 1])] - corners[0]
    sides = np.sqrt(np.einsum("ij,ij->i", spans, spans))
    return centre, spans / sides[:, None], sides / 2.0


def edge_candidates_numpy(corners: Array, bound: Array, start: Array, direction: Array, n1: Array, n2: Array,
                          pair_distance: float, normals: Array, offsets: Array) -> tuple[Array, Array, Array]:
    """The twin of :func:`edge_candidates_kernel`: (values (12,), points (12, 3), normals (12, 3))."""
    value, point, normal = np.full(12, -np.inf), np.zeros((12, 3)), np.zeros((12, 3))
    centre, axes, half = box_frame(corners)
    first = (start - centre) @ axes.T
    second = first + direction @ axes.T
    low, high = np.minimum(first, second), np.maximum(first, second)
    middle, reach = EDGE_MIDDLE * half, EDGE_ALONG * half + bound[:, None]
    box, hull = np.nonzero(((low[None] <= (middle + reach)[:, None]) & (high[None] >= (middle - reach)[:, None]))
                           .all(axis=2))
    if box.size == 0:
        return value, point, normal
    p0 = corners[BOX_EDGES[box, 0]]
    u = corners[BOX_EDGES[box, 1]] - p0
    q0, v, m1, m2 = start[hull], direction[hull], n1[hull], n2[hull]
    w0 = p0 - q0
    a, b, c, d, e = _dot(u, u), _dot(u, v), _dot(v, v), _dot(u, w0), _dot(v, w0)
    denominator = a * c - b * b
    ok = denominator > 1e-12 * a * c
    safe = np.where(ok, denominator, 1.0)
    t, s = (b * e - c * d) / safe, (a * e - b * d) / safe
    ok &= (t > INTERIOR) & (t < 1.0 - INTERIOR) & (s > INTERIOR) & (s < 1.0 - INTERIOR)
    axis = np.column_stack([u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1], u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
                            u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]])
    axis /= np.maximum(np.sqrt(_dot(axis, axis)), 1e-300)[:, None]
    axis *= np.where(_dot(axis, m1 + m2) < 0.0, -1.0, 1.0)[:, None]
    g, on1, on2 = _dot(m1, m2), _dot(axis, m1), _dot(axis, m2)
    ok &= (on1 - g * on2 >= -1e-12) & (on2 - g * on1 >= -1e-12)
    on_box = p0 + t[:, None] * u
    gap = _dot(axis, on_box - (q0 + s[:, None] * v))
    ok &= (gap > 0.0) | (gap >= pair_distance - DEPTH_TOLERANCE)
    behind = ok & (gap <= 0.0)
    if behind.any():
        ok[behind] = np.max(on_box[behind] @ normals.T - offsets, axis=1) <= 0.0
    kept = np.flatnonzero(ok)
    if kept.size:
        order = kept[np.lexsort((-gap[kept], box[kept]))]  # by box edge, largest e first (stable)
        best = order[np.flatnonzero(np.diff(box[order], prepend=-1))]
        value[box[best]], point[box[best]], normal[box[best]] = gap[best], on_box[best], axis[best]
    return value, point, normal


def _dot(x: Array, y: Array) -> Array:
    """Row-wise dot products of two (m, 3) arrays."""
    return x[:, 0] * y[:, 0] + x[:, 1] * y[:, 1] + x[:, 2] * y[:, 2]


def edge_candidates_kernel(corners: Array, bound: Array, pieces: NDArray[np.int64], pair_distance: Array,
                           piece_blocks: NDArray[np.int64], block_first: NDArray[np.int64], block_centre: Array,
                           block_radius: Array, start: Array, direction: Array, n1: Array, n2: Array,
                           original: NDArray[np.int64], plane_first: NDArray[np.int64], normals: Array,
                           offsets: Array, value: Array, point: Array, normal: Array, best: NDArray[np.int64]) -> None:
    """Fill value (P, 12) (−∞ on entry), point and normal (P, 12, 3) for the P pieces ``pieces``.

    One call per box for all its pieces (module docstring, per piece p: ``bound[p]``,
    ``pair_distance[p]``). The pieces' edges are stored flat in blocks of nearby edges
    (:class:`graspqp.limits.piece_edges.PieceEdges`): piece j owns blocks
    ``piece_blocks[j]:piece_blocks[j + 1]``, block b the edges ``block_first[b]:block_first[b + 1]``
    inside the ball (``block_centre[b]``, ``block_radius[b]``) that holds every edge's own
    ball, so a block farther than that from the box's ball is skipped without changing any
    answer; ``original`` is each edge's index in its piece, for ties (the first piece edge).
    ``best`` (P, 12) is scratch.
    """
    c0, c1, c2 = (corners[0, 0] + corners[7, 0]) / 2.0, (corners[0, 1] + corners[7, 1]) / 2.0, \
        (corners[0, 2] + corners[7, 2]) / 2.0
    axes = np.empty((3, 3))
    half = np.empty(3)
    for j in range(3):
        index = 4 >> j
        s0, s1, s2 = corners[index, 0] - corners[0, 0], corners[index, 1] - corners[0, 1], corners[index, 2] - corners[0, 2]
        side = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        axes[j, 0], axes[j, 1], axes[j, 2] = s0 / side, s1 / side, s2 / side
        half[j] = side / 2.0
    scratch = np.empty((2, 3))
    near = np.empty(12, dtype=np.bool_)
    grown = np.empty((2, 12, 3))  # per box edge k and axis j: middle − reach, middle + reach
    for p in range(pieces.shape[0]):
        widest = 0.0
        for k in range(12):
            widest = max(widest, bound[p, k])
            for j in range(3):
                middle, reach = EDGE_MIDDLE[k, j] * half[j], EDGE_ALONG[k, j] * half[j] + bound[p, k]
                grown[0, k, j], grown[1, k, j] = middle - reach, middle + reach
        radius = math.sqrt(half[0] * half[0] + half[1] * half[1] + half[2] * half[2]) + widest
        piece = pieces[p]
        for b in range(piece_blocks[piece], piece_blocks[piece + 1]):
            x0, x1, x2 = block_centre[b, 0] - c0, block_centre[b, 1] - c1, block_centre[b, 2] - c2
            if math.sqrt(x0 * x0 + x1 * x1 + x2 * x2) > radius + block_radius[b]:
                continue
            # Every edge of the block lies within block_radius of its centre along each box axis,
            # so a box edge whose grown interval misses the centre's by that much meets none of them.
            any_near = False
            for k in range(12):
                near[k] = True
                for j in range(3):
                    f = x0 * axes[j, 0] + x1 * axes[j, 1] + x2 * axes[j, 2]
                    if f - block_radius[b] > grown[1, k, j] or f + block_radius[b] < grown[0, k, j]:
                        near[k] = False
                any_near = any_near or near[k]
            if not any_near:
                continue
            for i in range(block_first[b], block_first[b + 1]):
                # First the bounding spheres (box grown by the widest bound; the edge about its middle).
                h0, h1, h2 = direction[i, 0] / 2.0, direction[i, 1] / 2.0, direction[i, 2] / 2.0
                m0, m1, m2 = start[i, 0] + h0 - c0, start[i, 1] + h1 - c1, start[i, 2] + h2 - c2
                reach_i = radius + math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
                if m0 * m0 + m1 * m1 + m2 * m2 > reach_i * reach_i:
                    continue
                _edge_candidates(corners, c0, c1, c2, axes, grown, radius, p, i, near, start, direction, n1,
                                 n2, original[i], pair_distance[p], plane_first[piece], plane_first[piece + 1],
                                 normals, offsets, scratch, value, point, normal, best)


def _edge_candidates(corners: Array, c0: float, c1: float, c2: float, axes: Array, grown: Array, radius: float,
                     p: int, i: int, near: NDArray[np.bool_], start: Array, direction: Array,
                     n1: Array, n2: Array, rank: int, pair_distance: float, first_plane: int, end_plane: int,
                     normals: Array, offsets: Array, scratch: Array, value: Array, point: Array, normal: Array,
                     best: NDArray[np.int64]) -> None:
    """Piece edge i against the box edges k with ``near[k]``: update row p of value, point, normal and
    best (the edge's rank) per box edge; the piece's planes are ``first_plane:end_plane``.

    One function (~60 lines): the pair loop shares the edge's floats (a call per pair would cost
    more than the pair).
    """
    for j in range(3):
        f = (start[i, 0] - c0) * axes[j, 0] + (start[i, 1] - c1) * axes[j, 1] + (start[i, 2] - c2) * axes[j, 2]
        g2 = f + (direction[i, 0] * axes[j, 0] + direction[i, 1] * axes[j, 1] + direction[i, 2] * axes[j, 2])
        scratch[0, j], scratch[1, j] = min(f, g2), max(f, g2)
    v0, v1, v2 = direction[i, 0], direction[i, 1], direction[i, 2]
    for k in range(12):
        if not near[k] \
                or scratch[0, 0] > grown[1, k, 0] or scratch[1, 0] < grown[0, k, 0] \
                or scratch[0, 1] > grown[1, k, 1] or scratch[1, 1] < grown[0, k, 1] \
                or scratch[0, 2] > grown[1, k, 2] or scratch[1, 2] < grown[0, k, 2]:
            continue
        q = corners[BOX_EDGES[k, 0]]
        u0, u1, u2 = corners[BOX_EDGES[k, 1], 0] - q[0], corners[BOX_EDGES[k, 1], 1] - q[1], \
            corners[BOX_EDGES[k, 1], 2] - q[2]
        w0, w1, w2 = q[0] - start[i, 0], q[1] - start[i, 1], q[2] - start[i, 2]
        a, b, c = u0 * u0 + u1 * u1 + u2 * u2, u0 * v0 + u1 * v1 + u2 * v2, v0 * v0 + v1 * v1 + v2 * v2
        d, e = u0 * w0 + u1 * w1 + u2 * w2, v0 * w0 + v1 * w1 + v2 * w2
        denominator = a * c - b * b
        if not denominator > 1e-12 * a * c:
            continue
        t, s = (b * e - c * d) / denominator, (a * e - b * d) / denominator
        if not (t > INTERIOR and t < 1.0 - INTERIOR and s > INTERIOR and s < 1.0 - INTERIOR):
            continue
        x0, x1, x2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        length = max(math.sqrt(x0 * x0 + x1 * x1 + x2 * x2), 1e-300)
        x0, x1, x2 = x0 / length, x1 / length, x2 / length
        m10, m11, m12, m20, m21, m22 = n1[i, 0], n1[i, 1], n1[i, 2], n2[i, 0], n2[i, 1], n2[i, 2]
        if x0 * (m10 + m20) + x1 * (m11 + m21) + x2 * (m12 + m22) < 0.0:
            x0, x1, x2 = -x0, -x1, -x2
        g = m10 * m20 + m11 * m21 + m12 * m22
        on1, on2 = x0 * m10 + x1 * m11 + x2 * m12, x0 * m20 + x1 * m21 + x2 * m22
        if not (on1 - g * on2 >= -1e-12 and on2 - g * on1 >= -1e-12):
            continue
        b0, b1, b2 = q[0] + t * u0, q[1] + t * u1, q[2] + t * u2
        gap = (x0 * (b0 - (start[i, 0] + s * v0)) + x1 * (b1 - (start[i, 1] + s * v1))
               + x2 * (b2 - (start[i, 2] + s * v2)))
        # Ties: the first piece edge, as the twin's stable sort (edges are visited block by block).
        if not (gap > value[p, k] or (gap == value[p, k] and rank < best[p, k])):
            continue
        if not gap > 0.0:
            if gap < pair_distance - DEPTH_TOLERANCE:
                continue
            inside = True
            for f in range(first_plane, end_plane):
                if b0 * normals[f, 0] + b1 * normals[f, 1] + b2 * normals[f, 2] - offsets[f] > 0.0:
                    inside = False
                    break
            if not inside:
                continue
        value[p, k], best[p, k] = gap, rank
        point[p, k, 0], point[p, k, 1], point[p, k, 2] = b0, b1, b2
        normal[p, k, 0], normal[p, k, 1], normal[p, k, 2] = x0, x1, x2


def edge_rows_kernel(corners: Array, corner_values: Array, pieces: NDArray[np.int64], pair_distance: Array,
                     witness: Array, limit: Array, nearer_by: float, piece_blocks: NDArray[np.int64],
                     block_first: NDArray[np.int64], block_centre: Array, block_radius: Array, start: Array,
                     direction: Array, n1: Array, n2: Array, original: NDArray[np.int64],
                     plane_first: NDArray[np.int64], normals: Array, offsets: Array, bound: Array, value: Array,
                     point: Array, normal: Array, best: NDArray[np.int64], out_position: NDArray[np.int64],
                     out_edge: NDArray[np.int64], out_value: Array, out_point: Array, out_normal: Array) -> int:
    """The edge rows of one box on P pieces in one call: what
    :meth:`graspqp.limits.piece_edges.PieceEdges.edge_rows_of_pieces` does around
    :func:`edge_candidates_kernel` in numpy, in the same order and the same floating-point operations.

    Per piece p and box edge k, with m_pk the smaller of its two corners' values
    (``corner_values[p]``): bound = max(min(m_pk, limit[p]), 0) + 1e-9; then the candidates;
    then a row wherever value > −∞, value < limit[p], value < m_pk − ``nearer_by`` and
    |point − witness[p]|² ≥ 1e-18, written to the first m entries of the out arrays (each
    sized 12 P) piece by piece in box-edge order; returns m. ``bound``, ``value``
    (−∞ on entry), ``point``, ``normal`` and ``best`` are the candidates' scratch.
    """
    count = pieces.shape[0]
    for p in range(count):
        for k in range(12):
            nearer = min(corner_values[p, BOX_EDGES[k, 0]], corner_values[p, BOX_EDGES[k, 1]])
            bound[p, k] = max(min(nearer, limit[p]), 0.0) + 1e-9
    edge_candidates_kernel(corners, bound, pieces, pair_distance, piece_blocks, block_first, block_centre,
                           block_radius, start, direction, n1, n2, original, plane_first, normals, offsets, value,
                           point, normal, best)
    m = 0
    for p in range(count):
        for k in range(12):
            e = value[p, k]
            nearer = min(corner_values[p, BOX_EDGES[k, 0]], corner_values[p, BOX_EDGES[k, 1]])
            if not (e > -np.inf and e < limit[p] and e < nearer - nearer_by):
                continue
            o0, o1, o2 = point[p, k, 0] - witness[p, 0], point[p, k, 1] - witness[p, 1], point[p, k, 2] - witness[p, 2]
            if not o0 * o0 + o1 * o1 + o2 * o2 >= 1e-18:
                continue
            out_position[m], out_edge[m], out_value[m] = p, k, e
            for a in range(3):
                out_point[m, a], out_normal[m, a] = point[p, k, a], normal[p, k, a]
            m += 1
    return m


#: The plain helpers :func:`edge_candidates_kernel` calls (compiled with it).
HELPERS = (_edge_candidates,)
#: ... and those :func:`edge_rows_kernel` calls.
ROW_HELPERS = (_edge_candidates, edge_candidates_kernel)
