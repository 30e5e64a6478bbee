r"""The largest face-plane value of convex pieces, pruned by normal cones: compiled kernels and numpy twins.

A convex piece is {x : nᵢ·x ≤ bᵢ for every face i}. For a point x the largest face-plane
value

    v(x) = maxᵢ (nᵢ·x − bᵢ)

is the signed distance inside the piece and a lower bound of it outside; for a box with
centre c, axes r_j and half sides h_j the same maximum over

    nᵢ·c − bᵢ − Σ_j h_j |nᵢ·r_j|

is a lower bound of the box-piece distance (:class:`~graspqp.limits.ObjectObstacle`). Scan
pieces have hundreds to ~2,000 faces, so both are evaluated cluster by cluster: the faces
of a piece are grouped by normal direction into cones (axis u, half-angle θ, and
s_min = minᵢ (bᵢ − nᵢ·p) for a point p inside the piece), and with v = x − p, α = ∠(u, v),

    maxᵢ∈C (nᵢ·x − bᵢ) ≤ |v| cos(max(0, α − θ)) − s_min      (cone bound U_C)

since nᵢ·x − bᵢ = nᵢ·v − (bᵢ − nᵢ·p). Clusters are evaluated in decreasing U_C until the
next bound (plus :data:`BOUND_MARGIN`, for rounding) is below the best value found: the
maximum found is the maximum over all faces, face for face the same products. The argmax
ties go to the lowest original face index, as :func:`numpy.argmax` does.

The ``*_numpy`` functions are the twins: the whole evaluation in numpy, what runs without
numba (:mod:`graspqp._jit`). The kernels are plain loops for numba and are only called
compiled.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "BOUND_MARGIN",
    "box_lower_bounds_kernel",
    "box_lower_bounds_numpy",
    "boxes_near_pieces_kernel",
    "point_maxima_kernel",
    "point_maxima_numpy",
]

Array = NDArray[np.float64]

#: Added to each cone bound (metres) so rounding never prunes a cluster holding the maximum.
BOUND_MARGIN = 1e-9


def fma(a: float, b: float, c: float) -> float:
    """a·b + c. Compiled (:func:`graspqp._jit.compiled`) it is the fused multiply-add,
    one rounding: the face values x·n − b are then ``fma(x₂, n₂, fma(x₁, n₁, x₀ n₀)) − b``,
    bit for bit what numpy's ``points @ normals.T − offsets`` gives through OpenBLAS's FMA
    kernels (x86-64 with FMA), so the twins pick the same faces, ties included."""
    return a * b + c


def _cone_bounds(x0: float, x1: float, x2: float, piece: int, reference: Array, first: Array, last: Array,
                 axes: Array, cos_half: Array, sin_half: Array, s_min: Array, out: Array) -> None:
    """U_C + margin for every cluster C of ``piece`` at the point x, into out[C] (reference[C]: p_C)."""
    for c in range(first[piece], last[piece]):
        v0, v1, v2 = x0 - reference[c, 0], x1 - reference[c, 1], x2 - reference[c, 2]
        length = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        if length < 1e-300:
            out[c] = -s_min[c] + BOUND_MARGIN
            continue
        cos_a = (axes[c, 0] * v0 + axes[c, 1] * v1 + axes[c, 2] * v2) / length
        cos_a = min(1.0, max(-1.0, cos_a))
        if cos_a >= cos_half[c]:
            out[c] = length - s_min[c] + BOUND_MARGIN
        else:
            sin_a = math.sqrt(max(0.0, 1.0 - cos_a * cos_a))
            out[c] = length * (cos_a * cos_half[c] + sin_a * sin_half[c]) - s_min[c] + BOUND_MARGIN


def _probe_cluster(x0: float, x1: float, x2: float, piece: int, reference: Array, first: Array, last: Array,
                   axes: Array) -> int:
    """The cluster of ``piece`` whose axis points most towards x from its reference point
    (no square roots): evaluated first, it usually holds the maximum."""
    cluster, score = first[piece], -np.inf
    for c in range(first[piece], last[piece]):
        value = axes[c, 0] * (x0 - reference[c, 0]) + axes[c, 1] * (x1 - reference[c, 1]) + axes[c, 2] * (x2 - reference[c, 2])
        if value > score:
            cluster, score = c, value
    return cluster


def _next_cluster(scratch: Array, start: int, stop: int, best: float) -> int:
    """The unvisited cluster with the largest bound in scratch[start:stop], or −1 when no
    bound reaches ``best`` (no face there can beat it)."""
    cluster, bound = -1, -np.inf
    for c in range(start, stop):
        if scratch[c] > bound:
            cluster, bound = c, scratch[c]
    return cluster if bound >= best else -1


def box_lower_bounds_kernel(centre: Array, rotation: Array, half: Array, radius: float, within: float,
                            near: float, low: Array, high: Array, reference: Array, first: Array, last: Array,
                            face_start: Array, axes: Array, cos_half: Array, sin_half: Array, s_min: Array,
                            normals: Array, offsets: Array, scratch: Array, out: Array) -> None:
    """out[p] < near iff piece p is a candidate for a box (centre, rotation columns r_j, half sides):

    first the bounding-sphere gap to the piece's bounding box, then (if below ``within``)
    maxᵢ (nᵢ·c − bᵢ − Σ_j h_j |nᵢ·r_j|), stopped as soon as a value reaches ``near`` ≤ ``within``
    (the rows' threshold, :mod:`graspqp.limits.row_pruning`; ``near`` = ``within`` keeps them all).
    One function (~60 lines): the cluster loop shares the body's floats.
    """
    c0, c1, c2 = centre[0], centre[1], centre[2]
    h0, h1, h2 = half[0], half[1], half[2]
    for p in range(low.shape[0]):
        g0 = c0 - min(max(c0, low[p, 0]), high[p, 0])
        g1 = c1 - min(max(c1, low[p, 1]), high[p, 1])
        g2 = c2 - min(max(c2, low[p, 2]), high[p, 2])
        gap = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2) - radius
        if gap >= within:
            out[p] = gap
            continue
        best = -np.inf
        probe = cluster = _probe_cluster(c0, c1, c2, p, reference, first, last, axes)
        while cluster >= 0:
            for i in range(face_start[cluster], face_start[cluster + 1]):
                n0, n1, n2 = normals[i, 0], normals[i, 1], normals[i, 2]
                support = (h0 * abs(n0 * rotation[0, 0] + n1 * rotation[1, 0] + n2 * rotation[2, 0])
                           + h1 * abs(n0 * rotation[0, 1] + n1 * rotation[1, 1] + n2 * rotation[2, 1])
                           + h2 * abs(n0 * rotation[0, 2] + n1 * rotation[1, 2] + n2 * rotation[2, 2]))
                value = n0 * c0 + n1 * c1 + n2 * c2 - offsets[i] - support
                if value > best:
                    best = value
            if best >= near:
                break
            if cluster == probe:  # the probe did not settle it: now every other cluster's bound
                _cone_bounds(c0, c1, c2, p, reference, first, last, axes, cos_half, sin_half, s_min, scratch)
            scratch[cluster] = -np.inf
            cluster = _next_cluster(scratch, first[p], last[p], best)
        out[p] = best


def point_maxima_kernel(points: Array, pieces: Array, reference: Array, first: Array, last: Array,
                        face_start: Array, axes: Array, cos_half: Array, sin_half: Array, s_min: Array,
                        normals: Array, offsets: Array, original: Array, within: float, scratch: Array,
                        values: Array, faces: Array) -> None:
    """values[j, k] = maxᵢ (nᵢ·x_k − bᵢ) over the faces of piece ``pieces[j]``, faces[j, k] the
    (sorted) face index; where the maximum is ≥ ``within`` the search may stop at the first
    face value ≥ ``within`` (values[j, k] is then only known to be ≥ ``within``)."""
    for j in range(pieces.shape[0]):
        piece = pieces[j]
        for k in range(points.shape[0]):
            x0, x1, x2 = points[k, 0], points[k, 1], points[k, 2]
            best, face = -np.inf, -1
            probe = cluster = _probe_cluster(x0, x1, x2, piece, reference, first, last, axes)
            while cluster >= 0:
                for i in range(face_start[cluster], face_start[cluster + 1]):
                    value = fma(x2, normals[i, 2], fma(x1, normals[i, 1], x0 * normals[i, 0])) - offsets[i]
                    if value > best or (value == best and original[i] < original[face]):
                        best, face = value, i
                if best >= within:
                    break
                if cluster == probe:
                    _cone_bounds(x0, x1, x2, piece, reference, first, last, axes, cos_half, sin_half, s_min, scratch)
                scratch[cluster] = -np.inf
                cluster = _next_cluster(scratch, first[piece], last[piece], best)
            values[j, k] = best
            faces[j, k] = face


def boxes_near_pieces_kernel(centres: Array, rotations: Array, halves: Array, radii: Array, corners: Array,
                             within: float, near: Array, low: Array, high: Array, reference: Array, first: Array, last: Array,
                             face_start: Array, axes: Array, cos_half: Array, sin_half: Array, s_min: Array,
                             normals: Array, offsets: Array, original: Array, scratch: Array, bounds: Array,
                             candidates: Array, counts: Array, values: Array, faces: Array) -> None:
    """For each box b: its lower bounds per piece (:func:`box_lower_bounds_kernel`, rows'
    threshold near[b]), its candidate pieces candidates[b, :counts[b]] (bound < near[b], in
    piece order) and the face-plane maxima of its corners on each candidate
    (:func:`point_maxima_kernel`, stopped at near[b]) in values[b, j] and faces[b, j]."""
    for b in range(centres.shape[0]):
        box_lower_bounds_kernel(centres[b], rotations[b], halves[b], radii[b], within, near[b], low, high, reference,
                                first,
                                last, face_start, axes, cos_half, sin_half, s_min, normals, offsets, scratch,
                                bounds[b])
        count = 0
        for p in range(bounds.shape[1]):
            if bounds[b, p] < near[b]:
                candidates[b, count] = p
                count += 1
        counts[b] = count
        point_maxima_kernel(corners[b], candidates[b, :count], reference, first, last, face_start, axes, cos_half,
                            sin_half, s_min, normals, offsets, original, near[b], scratch, values[b], faces[b])


def box_lower_bounds_numpy(centre: Array, rotation: Array, half: Array, radius: float, within: float,
                           low: Array, high: Array, planes: list[tuple[Array, Array]]) -> Array:
    """The twin of :func:`box_lower_bounds_kernel`: per piece the gap, or the full lower bound.

    Where the kernel stops early (a value ≥ ``within``), both are ≥ ``within``.
    """
    gaps = np.linalg.norm(centre - np.clip(centre, low, high), axis=1) - radius
    out = gaps.copy()
    for p in np.flatnonzero(gaps < within).tolist():
        normals, offsets = planes[p]
        support = np.abs(normals @ rotation) @ half
        out[p] = float(np.max(normals @ centre - offsets - support))
    return out


def point_maxima_numpy(points: Array, normals: Array, offsets: Array) -> tuple[Array, Array]:
    """The twin of :func:`point_maxima_kernel` on one piece's (unsorted) planes: (values, face indices)."""
    values = points @ normals.T - offsets
    best = np.argmax(values, axis=1)
    return values[np.arange(points.shape[0]), best], best
