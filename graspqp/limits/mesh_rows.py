"""The collision rows of boxes near a mesh obstacle's convex pieces, as arrays.

For each box (palm, links) and each candidate piece (:meth:`PiecePlanes.boxes_near_pieces`:
bounding boxes, then face-plane lower bounds), the rows are the piece's closest pair (FCL,
through the obstacle's ``closest_pair``) if within the detection distance, then each box
corner whose face-plane value (a lower bound of its distance to the piece) is within it,
except the pair's own witness point (:mod:`graspqp.limits.row_gather`); after every piece's
rows, the box edges crossing a piece edge (:mod:`graspqp.limits.piece_edges`; none when no
box edge is nearer a piece edge than its corners are). Labels
``"<body>/<obstacle>:p<piece>"``, ``…:c<corner>`` and ``…:e<edge>`` are made once per (body, piece).
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..hands.base import Body
from .._jit import compiled
from .piece_edges import PieceEdges
from .piece_planes import PiecePlanes
from .proximity import EMPTY_ROWS, ProximityRows
from .row_gather import gather_rows_kernel, gather_rows_numpy

__all__ = ["ClosestPair", "MeshBoxRows"]

Array = NDArray[np.float64]

#: (body, pieces) → per piece (signed distance, witness point on the body, unit ∂d/∂w).
ClosestPair = Callable[[Body, Sequence[int]], list[tuple[float, Array, Array]]]


class MeshBoxRows:
    """Rows of boxes near the convex pieces of a mesh (see the module docstring).

    Args:
        planes: the pieces' face planes.
        obstacle_name: used in labels.
        compile: use the numba kernels when numba is available.
        edges: the pieces' sharp edges, for the edge-on-edge rows (None: no edge rows).
    """

    def __init__(self, planes: PiecePlanes, obstacle_name: str, compile: bool = True,
                 edges: PieceEdges | None = None) -> None:
        self.planes = planes
        self.edges = edges
        self.obstacle_name = obstacle_name
        self._gather = compiled(gather_rows_kernel) if compile else None
        self._labels: dict[tuple[str, int], tuple[str, ...]] = {}
        self._edge_labels: dict[tuple[str, int], tuple[str, ...]] = {}

    def rows_of(self, boxes: Sequence[Body], within: float, closest_pair: ClosestPair,
                near: Sequence[float] | None = None) -> list[ProximityRows]:
        """Each box's rows, in order (pairs and corners piece by piece, then edges).

        ``near[b]`` ≤ ``within`` is box b's rows' threshold (default ``within``): its rows
        below ``near[b]`` are those of ``near[b] = within``, bit for bit, and its rows left
        out are all ≥ ``near[b]`` (:mod:`graspqp.limits.row_pruning`).
        """
        centres = np.array([body.translation for body in boxes])
        rotations = np.array([body.rotation for body in boxes])
        halves = np.array([body.size for body in boxes]) / 2.0
        radii = np.array([body.radius for body in boxes])
        corners = np.array([body.vertices() for body in boxes])
        thresholds = np.full(len(boxes), within) if near is None else np.minimum(np.asarray(near, dtype=float), within)
        candidates, values, normals = self.planes.boxes_near_pieces(centres, rotations, halves, radii, corners, within,
                                                                    thresholds)
        return [self._box_rows(body, pieces, corners[b], values[b, : len(pieces)], normals[b, : len(pieces)], within,
                               float(thresholds[b]), closest_pair) if pieces else EMPTY_ROWS
                for b, (body, pieces) in enumerate(zip(boxes, candidates))]

    def _box_rows(self, body: Body, pieces: list[int], corners: Array, values: Array, normals: Array, within: float,
                  near: float, closest_pair: ClosestPair) -> ProximityRows:
        """One box's rows on its candidate pieces (gather, then edges; see :meth:`rows_of`).

        A piece the box touches or penetrates (d ≤ 0) has its edges searched up to
        max(``near``, −d + 2 µm) (capped at ``within``) and its corner values made exact up to
        that: an edge row there may lie inside the piece, as deep as the pair less 1 µm
        (:mod:`graspqp.limits.piece_edges`), and then as far as −d + 1 µm from the box edge's
        crossing point; so every such row of the full build is found again.
        """
        count = len(pieces)
        pair_distance = np.zeros(count)
        pair_point = np.zeros((count, 3))
        pair_normal = np.zeros((count, 3))
        kept = np.zeros(count, dtype=bool)
        for j, (distance, point, normal) in enumerate(closest_pair(body, pieces)):
            if distance < within:
                pair_distance[j], pair_point[j], pair_normal[j], kept[j] = distance, point, normal, True
        if not kept.any():
            return EMPTY_ROWS
        limit = np.full(count, near)
        if near < within:
            touching = np.flatnonzero(kept & (pair_distance <= 0.0)).tolist()
            if touching:
                values, normals = values.copy(), normals.copy()
            for j in touching:
                limit[j] = min(within, max(near, 2e-6 - pair_distance[j]))
                if limit[j] > near:
                    values[j: j + 1], normals[j: j + 1] = self.planes.point_maxima(
                        corners, np.array([pieces[j]], dtype=np.int64), float(limit[j]))
        arguments = (corners, values, normals, pair_distance, pair_point, pair_normal, kept, near)
        if self._gather is None:
            distance, point, normal, codes = gather_rows_numpy(*arguments)
        else:
            distance, point, normal = np.empty(9 * count), np.empty((9 * count, 3)), np.empty((9 * count, 3))
            codes = np.empty(9 * count, dtype=np.int64)
            rows = self._gather(*arguments, distance, point, normal, codes)
            distance, point, normal, codes = distance[:rows], point[:rows], normal[:rows], codes[:rows]
        tables = [self.labels(body.name, piece) for piece in pieces]
        labels = tuple(tables[code // 9][code % 9] for code in codes.tolist())
        # An edge row is no nearer than its piece (e ≥ d > 0, or e ≤ 0 only where d ≤ 0): a
        # piece whose pair is at or beyond the rows' threshold has none.
        near_pieces = np.flatnonzero(kept & (pair_distance < limit))
        if self.edges is not None and near_pieces.size:
            position, edges, value, at, towards = self.edges.edge_rows_of_pieces(
                corners, values[near_pieces], pair_distance[near_pieces], pair_point[near_pieces],
                np.asarray(pieces, dtype=np.int64)[near_pieces], limit[near_pieces])
            if edges.size:
                distance, point = np.concatenate([distance, value]), np.concatenate([point, at])
                normal = np.concatenate([normal, towards])
                named = [pieces[j] for j in near_pieces[position].tolist()]
                labels = labels + tuple(self.edge_labels(body.name, piece)[k] for piece, k in zip(named, edges.tolist()))
        return ProximityRows(distance, point, normal, labels)

    def edge_rows(self, body_name: str, corners: Array, corner_values: Array, pair_distance: float, witness: Array,
                  piece: int, within: float) -> ProximityRows:
        """The edge-on-edge rows of a box on one piece (:meth:`PieceEdges.edge_rows`), labelled."""
        assert self.edges is not None
        edges, value, point, normal = self.edges.edge_rows(corners, corner_values, pair_distance, witness, piece,
                                                           within)
        if edges.size == 0:
            return EMPTY_ROWS
        table = self.edge_labels(body_name, piece)
        return ProximityRows(value, point, normal, tuple(table[k] for k in edges.tolist()))

    def edge_labels(self, body_name: str, piece: int) -> tuple[str, ...]:
        """The 12 edge labels ``"<pair label>:e<edge>"`` of a body and a piece, made once."""
        key = (body_name, piece)
        labels = self._edge_labels.get(key)
        if labels is None:
            pair = self.labels(body_name, piece)[0]
            labels = self._edge_labels[key] = tuple(f"{pair}:e{k}" for k in range(12))
        return labels

    def labels(self, body_name: str, piece: int) -> tuple[str, ...]:
        """(pair label, the 8 corner labels) of a body and a piece, made once."""
        key = (body_name, piece)
        labels = self._labels.get(key)
        if labels is None:
            pair = f"{body_name}/{self.obstacle_name}" + (f":p{piece}" if self.planes.count > 1 else "")
            labels = self._labels[key] = (pair,) + tuple(f"{pair}:c{i}" for i in range(8))
        return labels
