"""The face planes of a mesh obstacle's convex pieces, grouped by normal cones for pruned maxima.

:class:`PiecePlanes` holds every piece's face planes (nᵢ·x ≤ bᵢ) and answers the two
questions :class:`~graspqp.limits.ObjectObstacle` asks per step of a mesh: which pieces a
box may be near (:meth:`PiecePlanes.box_lower_bounds`), and the largest face-plane value of
points (:meth:`PiecePlanes.point_maxima`). With numba both run as the pruned kernels of
:mod:`graspqp.limits.plane_kernels`; without it, as their numpy twins (same answers).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from .._jit import compiled
from .plane_kernels import (
    _cone_bounds,
    _next_cluster,
    _probe_cluster,
    box_lower_bounds_kernel,
    boxes_near_pieces_kernel,
    box_lower_bounds_numpy,
    point_maxima_kernel,
    point_maxima_numpy,
)

__all__ = ["CONE_COUNT", "PiecePlanes"]

Array = NDArray[np.float64]

#: Directions (a Fibonacci sphere) the faces of a piece are grouped around.
CONE_COUNT = 96


def fibonacci_directions(count: int) -> Array:
    """(count, 3) unit vectors spread evenly over the sphere."""
    index = np.arange(count) + 0.5
    z = 1.0 - 2.0 * index / count
    angle = np.pi * (1.0 + 5.0**0.5) * index
    ring = np.sqrt(1.0 - z * z)
    return np.column_stack([ring * np.cos(angle), ring * np.sin(angle), z])


class PiecePlanes:
    """Face planes of convex pieces, sorted by piece then by normal cone.

    Args:
        planes: per piece (normals (F, 3), offsets (F,)), the piece = {x : n·x ≤ b}.
        vertices: per piece its vertices (the reference point inside is their mean).
        compile: use the numba kernels when numba is available (else the numpy twins).
    """

    def __init__(self, planes: Sequence[tuple[Array, Array]], vertices: Sequence[Array], compile: bool = True) -> None:
        self.planes = [(np.ascontiguousarray(n), np.ascontiguousarray(b)) for n, b in planes]
        # Bitwise-equal planes (a flat cap split into triangles) give equal values; the
        # first one wins ties, as in numpy's argmax, so only it is kept for the kernels.
        distinct = [np.sort(np.unique(np.column_stack([n, b]), axis=0, return_index=True)[1]) for n, b in self.planes]
        self.low = np.array([v.min(axis=0) for v in vertices])
        self.high = np.array([v.max(axis=0) for v in vertices])
        self.reference = np.array([v.mean(axis=0) for v in vertices])
        directions = fibonacci_directions(CONE_COUNT)
        normals, offsets, original, face_start, axes, cos_half, s_min = [], [], [], [0], [], [], []
        references: list[Array] = []
        first, last = [], []
        for piece, (all_normals, all_offsets) in enumerate(self.planes):
            kept = distinct[piece]
            n, b = all_normals[kept], all_offsets[kept]
            cone = np.argmax(n @ directions.T, axis=1)
            first.append(len(axes))
            for c in np.unique(cone).tolist():
                members = np.flatnonzero(cone == c)
                normals.append(n[members])
                offsets.append(b[members])
                original.append(kept[members])
                face_start.append(face_start[-1] + members.size)
                axes.append(directions[c])
                cos_half.append(float(np.clip(np.min(n[members] @ directions[c]), -1.0, 1.0)))
                # p_C: the mean of the cluster's planes' points nearest the piece centre (on the
                # piece's boundary, near those faces), so |x − p_C| is small for faces facing x.
                feet = self.reference[piece] - (n[members] @ self.reference[piece] - b[members])[:, None] * n[members]
                centre = feet.mean(axis=0)
                references.append(centre)
                s_min.append(float(np.min(b[members] - n[members] @ centre)))
            last.append(len(axes))
        self.normals = np.ascontiguousarray(np.concatenate(normals))
        self.offsets = np.concatenate(offsets)
        self.original = np.concatenate(original).astype(np.int64)
        self.face_start = np.array(face_start, dtype=np.int64)
        self.axes = np.array(axes)
        self.cos_half = np.array(cos_half)
        self.sin_half = np.sqrt(np.maximum(0.0, 1.0 - self.cos_half**2))
        self.s_min = np.array(s_min)
        self.cluster_reference = np.array(references)
        self.first = np.array(first, dtype=np.int64)
        self.last = np.array(last, dtype=np.int64)
        self._scratch = np.empty(len(axes))
        self._bounds_kernel = compiled(box_lower_bounds_kernel, (_cone_bounds, _probe_cluster, _next_cluster)) if compile else None
        self._maxima_kernel = compiled(point_maxima_kernel, (_cone_bounds, _probe_cluster, _next_cluster)) if compile else None
        self._boxes_kernel = (compiled(boxes_near_pieces_kernel, (_cone_bounds, _probe_cluster, _next_cluster,
                                                                     box_lower_bounds_kernel,
                                                                     point_maxima_kernel))
                              if compile else None)

    @property
    def count(self) -> int:
        """Number of pieces."""
        return len(self.planes)

    @property
    def compiled(self) -> bool:
        """Whether the numba kernels are in use."""
        return self._bounds_kernel is not None

    def box_lower_bounds(self, centre: Array, rotation: Array, half: Array, radius: float, within: float,
                         near: float | None = None) -> Array:
        """(P,) per piece a value < ``near`` iff the box may be within ``near`` of the piece
        (``near`` ≤ ``within``, default ``within``).

        The value is the bounding-sphere gap to the piece's bounding box when that is already
        ≥ ``within``, else maxᵢ (nᵢ·c − bᵢ − Σ_j h_j |nᵢ·r_j|) (a lower bound of the distance;
        the kernel stops at the first face value ≥ ``near``).
        """
        near = within if near is None else near
        if self._bounds_kernel is None:
            return box_lower_bounds_numpy(centre, rotation, half, radius, within, self.low, self.high, self.planes)
        out = np.empty(self.count)
        self._bounds_kernel(centre, rotation, half, radius, within, near, self.low, self.high, self.cluster_reference,
                            self.first, self.last, self.face_start, self.axes, self.cos_half, self.sin_half, self.s_min,
                            self.normals, self.offsets, self._scratch, out)
        return out

    def point_maxima(self, points: Array, pieces: Array, within: float = np.inf) -> tuple[Array, Array]:
        """(values (c, k), normals (c, k, 3)): maxᵢ (nᵢ·x − bᵢ) over the faces of each of the
        c ``pieces`` for each of the k points, and that face's normal (a maximum ≥ ``within``
        is only known to be ≥ ``within``: the kernel stops there)."""
        pieces = np.asarray(pieces, dtype=np.int64).reshape(-1)
        if self._maxima_kernel is None:
            values = np.empty((pieces.size, points.shape[0]))
            normals = np.empty((pieces.size, points.shape[0], 3))
            for j, piece in enumerate(pieces.tolist()):
                plane_normals, offsets = self.planes[piece]
                values[j], best = point_maxima_numpy(points, plane_normals, offsets)
                normals[j] = plane_normals[best]
            return values, normals
        values = np.empty((pieces.size, points.shape[0]))
        faces = np.empty((pieces.size, points.shape[0]), dtype=np.int64)
        self._maxima_kernel(points, pieces, self.cluster_reference, self.first, self.last, self.face_start, self.axes,
                            self.cos_half, self.sin_half, self.s_min, self.normals, self.offsets, self.original,
                            within, self._scratch, values, faces)
        return values, self.normals[faces]

    def boxes_near_pieces(self, centres: Array, rotations: Array, halves: Array, radii: Array, corners: Array,
                          within: float, near: Array | None = None) -> tuple[list[list[int]], Array, Array]:
        """For b boxes at once: each box's candidate pieces (:meth:`box_lower_bounds` below
        ``near[b]``, default ``within``), and the face-plane maxima of its corners on each
        (values (b, P, 8) and normals (b, P, 8, 3), row j for the j-th candidate; +inf past the
        candidates). A maximum ≥ ``near[b]`` is only known to be ≥ ``near[b]`` (the kernel stops there)."""
        boxes, pieces = centres.shape[0], self.count
        near = np.full(boxes, within) if near is None else np.asarray(near, dtype=np.float64)
        if self._boxes_kernel is None:
            values, normals = np.full((boxes, pieces, 8), np.inf), np.zeros((boxes, pieces, 8, 3))
            candidates = []
            for b in range(boxes):
                bounds = self.box_lower_bounds(centres[b], rotations[b], halves[b], float(radii[b]), within)
                chosen = np.flatnonzero(bounds < near[b])
                candidates.append(chosen.tolist())
                if chosen.size:
                    values[b, : chosen.size], normals[b, : chosen.size] = self.point_maxima(corners[b], chosen)
            return candidates, values, normals
        bounds = np.empty((boxes, pieces))
        chosen = np.empty((boxes, pieces), dtype=np.int64)
        counts = np.empty(boxes, dtype=np.int64)
        values = np.full((boxes, pieces, 8), np.inf)  # rows past a box's candidates: none near
        faces = np.zeros((boxes, pieces, 8), dtype=np.int64)
        self._boxes_kernel(centres, rotations, halves, radii, corners, within, near, self.low, self.high,
                           self.cluster_reference, self.first, self.last, self.face_start, self.axes, self.cos_half,
                           self.sin_half, self.s_min, self.normals, self.offsets, self.original, self._scratch, bounds,
                           chosen, counts, values, faces)
        candidates = [chosen[b, : counts[b]].tolist() for b in range(boxes)]
        return candidates, values, self.normals[faces]
