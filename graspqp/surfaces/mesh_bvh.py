"""A compiled closest-triangle query on an offset mesh: a bounding-volume tree and its numba kernel.

:class:`OffsetSurface <graspqp.surfaces.OffsetSurface>` answers a query point through FCL's BVH
and plain-Python arithmetic, ~20 µs per point in the BVH alone; with numba (and once a caller
asks for it, :meth:`~graspqp.surfaces.OffsetSurface.prefer_compiled`) this module answers the
whole query in one compiled call instead.

The tree. Triangles are ordered along a Morton (Z-order) curve of their bounding-box centres
and cut into leaves of :data:`LEAF_SIZE`; the leaves, padded with empty ones to a power of
two, are the bottom of a complete binary tree stored as a heap (node k has children 2k and
2k + 1, the root is node 1). Each node holds the axis-aligned box of its triangles; an empty
node's box is (+∞, −∞), infinitely far from every point. Built with a dozen numpy calls
(a few ms for 16k faces).

The search (depth first, nearer child first) skips a node whose box, or a triangle whose
disk, is farther than the best triangle found so far (times 1 + 1e-10: bounds are rounded too),
and compares triangles by d² = ‖x − p‖² with p from
:func:`~graspqp.geometry.triangles.closest_on_triangle`. Where the nearest triangle is unique
(no other within a factor 1 + 1e-10 in d²) FCL names the same one, and the answer is
:mod:`graspqp.surfaces.offset_point`'s arithmetic on it, the very operations of the Python
path: bit-identical. Where several are as near (p on an edge or vertex they share, about half
of a gripper's queries on a scan), which one FCL names decides p's last bits (a vertex is
a + (b − a) in one triangle, a in another), and a trajectory can follow those bits for
hundreds of steps. So such a point is searched again for every near triangle: if all give p
and the feature bit for bit (a shared vertex is often exactly a in each), the answer is the
same whichever FCL names (but for the face id, which only warm-starts convex meshes: the
compiled search serves non-convex ones); otherwise the point is flagged and the caller asks
FCL, as the Python path does. Every answer is then the Python path's, bit for bit (tested).
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from .._jit import numba_enabled
from ..geometry.triangles import closest_on_triangle, snap_region
from .offset_point import ANSWER_WIDTH, frame_and_curvature, offset_answer, snapped_feature

__all__ = ["LEAF_SIZE", "MeshTree", "build_mesh_tree", "compiled_offset_query"]

#: Triangles per leaf of the tree.
LEAF_SIZE = 2
_MORTON_BITS = 10
_STACK = 128  # deeper than any tree: depth ≤ log₂(faces) + 1, and each level pushes one sibling
#: A node or triangle is skipped when its lower bound on d² exceeds (1 + _MARGIN) · best d²: the
#: bounds are rounded too, and a skipped triangle is then no nearer than the best to 1e-10 relative.
_MARGIN = 1e-10


@dataclass(frozen=True)
class MeshTree:
    """The heap-ordered box tree of a mesh (module docstring).

    Attributes:
        lower, upper: (2L, 3) box corners of nodes 1 … 2L − 1 (row 0 unused), L leaves.
        leaf_faces: (L · LEAF_SIZE,) face ids, leaf by leaf, −1 for padding.
        slots: (L · LEAF_SIZE, 19) per slot of ``leaf_faces``, stored contiguously in the
            search's order: the triangle's first twelve face-table entries (the point-triangle
            kernel's row), then the centre c, unit normal n̂ and radius r of a disk in its plane
            that holds it (its centroid and largest distance to a corner).
        first_leaf: L, the node id of the first leaf.
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    leaf_faces: NDArray[np.int64]
    slots: NDArray[np.float64]
    first_leaf: int


def _morton(cells: NDArray[np.int64]) -> NDArray[np.int64]:
    """(F,) Morton codes of (F, 3) integer cells in [0, 2^10): the bits of x, y, z interleaved."""
    code = np.zeros(cells.shape[0], dtype=np.int64)
    for bit in range(_MORTON_BITS):
        for axis in range(3):
            code |= ((cells[:, axis] >> bit) & 1) << (3 * bit + axis)
    return code


def build_mesh_tree(face_table: NDArray[np.float64]) -> MeshTree:
    """The tree of the triangles of an offset surface's face table (rows a, b − a, c − a, ...)."""
    a = face_table[:, 0:3]
    b, c = a + face_table[:, 3:6], a + face_table[:, 6:9]
    low, high = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    centre = 0.5 * (low + high)
    span = np.maximum(centre.max(axis=0) - centre.min(axis=0), 1e-300)
    cells = np.clip(((centre - centre.min(axis=0)) / span * (2**_MORTON_BITS - 1)).astype(np.int64), 0,
                    2**_MORTON_BITS - 1)
    order = np.argsort(_morton(cells), kind="stable")
    faces = face_table.shape[0]
    leaves = 1 << max(0, int(np.ceil(np.log2(max(1, -(-faces // LEAF_SIZE))))))
    leaf_faces = np.full(leaves * LEAF_SIZE, -1, dtype=np.int64)
    leaf_faces[:faces] = order
    lower = np.full((2 * leaves, 3), np.inf)
    upper = np.full((2 * leaves, 3), -np.inf)
    padded_low = np.full((leaves * LEAF_SIZE, 3), np.inf)
    padded_high = np.full((leaves * LEAF_SIZE, 3), -np.inf)
    padded_low[:faces], padded_high[:faces] = low[order], high[order]
    lower[leaves:] = padded_low.reshape(leaves, LEAF_SIZE, 3).min(axis=1)
    upper[leaves:] = padded_high.reshape(leaves, LEAF_SIZE, 3).max(axis=1)
    centroid = (a + b + c) / 3.0
    radius = np.sqrt(np.max([np.sum((corner - centroid) ** 2, axis=1) for corner in (a, b, c)], axis=0))
    slots = np.zeros((leaves * LEAF_SIZE, 19))
    slots[:faces] = np.column_stack([face_table[:, 0:12], centroid, face_table[:, 12:15], radius])[order]
    level = leaves
    while level > 1:
        parents = np.arange(level // 2, level)
        lower[parents] = np.minimum(lower[2 * parents], lower[2 * parents + 1])
        upper[parents] = np.maximum(upper[2 * parents], upper[2 * parents + 1])
        level //= 2
    return MeshTree(lower, upper, leaf_faces, slots, leaves)


def _box_gap(x: float, y: float, z: float, lower: Any, upper: Any, node: int) -> float:
    """Squared distance from (x, y, z) to node ``node``'s box (∞ for an empty node)."""
    total = 0.0
    below, above = lower[node, 0] - x, x - upper[node, 0]
    step = below if below > above else above
    if step > 0.0:
        total += step * step
    below, above = lower[node, 1] - y, y - upper[node, 1]
    step = below if below > above else above
    if step > 0.0:
        total += step * step
    below, above = lower[node, 2] - z, z - upper[node, 2]
    step = below if below > above else above
    if step > 0.0:
        total += step * step
    return total


def _disk_gap(x: float, y: float, z: float, slots: Any, slot: int) -> float:
    """A lower bound on the squared distance from (x, y, z) to the triangle in slot ``slot``:
    h² + max(0, ‖w‖ − r)², h and w the parts of x − c along n̂ and in the plane."""
    dx, dy, dz = x - slots[slot, 12], y - slots[slot, 13], z - slots[slot, 14]
    h = dx * slots[slot, 15] + dy * slots[slot, 16] + dz * slots[slot, 17]
    across = dx * dx + dy * dy + dz * dz - h * h
    r = slots[slot, 18]
    if across > r * r:
        out = math.sqrt(across) - r
        return h * h + out * out
    return h * h


_END = -1  # the slot after a leaf's last triangle


def _slot_point(x: float, y: float, z: float, leaf_faces: Any, slots: Any, slot: int,
                bound: float) -> tuple[int, float, float, float, int, float]:
    """(face, p, region, d²) of the triangle in ``slot``; face :data:`_END` past the leaf's last
    triangle, d² = ∞ (p, region unset) when its disk is farther than ``bound``."""
    face = leaf_faces[slot]
    if face < 0:
        return _END, 0.0, 0.0, 0.0, 0, np.inf
    if _disk_gap(x, y, z, slots, slot) > bound:
        return face, 0.0, 0.0, 0.0, 0, np.inf
    px, py, pz, region = closest_on_triangle(x, y, z, slots[slot])
    return face, px, py, pz, region, (x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2


def closest_face(x: float, y: float, z: float, lower: Any, upper: Any, leaf_faces: Any, slots: Any,
                 first_leaf: int, slack: float, nodes: Any, gaps: Any) -> tuple[int, float, float, float, int, bool]:
    """(face, p, region, tied) of a closest triangle to (x, y, z) (module docstring); ``tied``:
    another triangle is as near, d² ≤ (1 + :data:`_MARGIN`) · best d² + ``slack`` (m²: for
    points on the mesh, where best d² = 0 and bounds are off by rounding). ``nodes``,
    ``gaps``: scratch stacks of :data:`_STACK` entries.

    Every triangle within that bound is evaluated (a node or triangle is only skipped when its
    lower bound exceeds the bound on the best so far), so ``tied`` sees every near-tie.
    """
    best, second, best_face = np.inf, np.inf, -1
    best_x = best_y = best_z = 0.0
    best_region = 0
    nodes[0], gaps[0] = 1, _box_gap(x, y, z, lower, upper, 1)
    top = 1
    while top > 0:
        top -= 1
        node, gap = nodes[top], gaps[top]
        if gap > best * (1.0 + _MARGIN) + slack:
            continue
        if node >= first_leaf:
            for slot in range((node - first_leaf) * LEAF_SIZE, (node - first_leaf + 1) * LEAF_SIZE):
                face, px, py, pz, region, d2 = _slot_point(x, y, z, leaf_faces, slots, slot,
                                                           best * (1.0 + _MARGIN) + slack)
                if face == _END:
                    break
                if d2 < best:
                    second = best
                    best, best_face, best_x, best_y, best_z, best_region = d2, face, px, py, pz, region
                elif d2 < second:
                    second = d2
            continue
        left, right = 2 * node, 2 * node + 1
        left_gap, right_gap = _box_gap(x, y, z, lower, upper, left), _box_gap(x, y, z, lower, upper, right)
        if left_gap <= right_gap:  # push the farther child first: the nearer one is searched first
            nodes[top], gaps[top], nodes[top + 1], gaps[top + 1] = right, right_gap, left, left_gap
        else:
            nodes[top], gaps[top], nodes[top + 1], gaps[top + 1] = left, left_gap, right, right_gap
        top += 2
    return best_face, best_x, best_y, best_z, best_region, second <= best * (1.0 + _MARGIN) + slack


def _same(a: float, b: float) -> bool:
    """a and b are the same float, bit for bit (0.0 and −0.0 differ)."""
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


def ties_agree(x: float, y: float, z: float, bound: float, px: float, py: float, pz: float, feature: int,
               face_table: Any, lower: Any, upper: Any, leaf_faces: Any, slots: Any, first_leaf: int,
               on_surface: float, nodes: Any, gaps: Any) -> bool:
    """Whether every triangle with d² ≤ ``bound`` gives the closest point p and the feature
    (:func:`~graspqp.surfaces.offset_point.snapped_feature`) bit for bit: then the answer does
    not depend on which of them FCL would name (typically a vertex shared as the first corner
    of each triangle; an edge's point is computed from opposite ends in its two triangles)."""
    nodes[0], gaps[0] = 1, _box_gap(x, y, z, lower, upper, 1)
    top = 1
    while top > 0:
        top -= 1
        node, gap = nodes[top], gaps[top]
        if gap > bound:
            continue
        if node >= first_leaf:
            for slot in range((node - first_leaf) * LEAF_SIZE, (node - first_leaf + 1) * LEAF_SIZE):
                face, qx, qy, qz, region, d2 = _slot_point(x, y, z, leaf_faces, slots, slot, bound)
                if face == _END:
                    break
                if d2 > bound:
                    continue
                if not (_same(qx, px) and _same(qy, py) and _same(qz, pz)):
                    return False
                if snapped_feature(x, y, z, face, face_table[face], qx, qy, qz, region, on_surface)[0] != feature:
                    return False
            continue
        nodes[top], gaps[top] = 2 * node, _box_gap(x, y, z, lower, upper, 2 * node)
        nodes[top + 1], gaps[top + 1] = 2 * node + 1, _box_gap(x, y, z, lower, upper, 2 * node + 1)
        top += 2
    return True


def offset_query_kernel(points: Any, face_table: Any, feature_table: Any, lower: Any, upper: Any,
                        leaf_faces: Any, slots: Any, first_leaf: int, rho: float, on_surface: float,
                        out: Any, tied: Any) -> None:
    """Fill ``out`` (N, :data:`ANSWER_WIDTH`) with the answers for (N, 3) ``points`` and ``tied``
    (N,) with whether another triangle is as near (:func:`closest_face`) and gives another
    answer (:func:`ties_agree`): those rows are the caller's to answer (FCL names the triangle
    there). Where the near triangles agree, the row names the one found first."""
    inverse_rho = 1.0 / rho
    slack = (1000.0 * on_surface) ** 2  # on_surface = 1e-12 of the mesh's size: 1e-9 of it, squared
    nodes = np.empty(_STACK, dtype=np.int64)
    gaps = np.empty(_STACK, dtype=np.float64)
    for i in range(points.shape[0]):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        face, px, py, pz, region, tie = closest_face(x, y, z, lower, upper, leaf_faces, slots, first_leaf, slack,
                                                     nodes, gaps)
        feature, gap = snapped_feature(x, y, z, face, face_table[face], px, py, pz, region, on_surface)
        if tie:
            d2 = (x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2
            tie = not ties_agree(x, y, z, d2 * (1.0 + _MARGIN) + slack, px, py, pz, feature, face_table, lower,
                                 upper, leaf_faces, slots, first_leaf, on_surface, nodes, gaps)
        tied[i] = tie
        if tie:
            continue
        answer = offset_answer(x, y, z, face, px, py, pz, gap, feature_table[feature], rho, inverse_rho,
                               on_surface)
        for j in range(ANSWER_WIDTH):
            out[i, j] = answer[j]


#: The kernel's callees, callees first: each is compiled against the ones before it.
_CALL_ORDER = (closest_on_triangle, snap_region, frame_and_curvature, snapped_feature, offset_answer, _box_gap,
               _disk_gap, _slot_point, closest_face, _same, ties_agree, offset_query_kernel)
_KERNEL: list[Callable[..., None] | None] = []


def compiled_offset_query() -> Callable[..., None] | None:
    """:func:`offset_query_kernel` compiled (numba), or None without numba or with ``GRASPQP_NO_JIT``.

    The callees live in three modules, where the Python path calls them as plain functions,
    so each is compiled as a copy whose globals name the compiled callees (the modules'
    own names are left alone).
    """
    if not numba_enabled():
        return None
    if not _KERNEL:
        import numba

        done: dict[str, Any] = {}
        for function in _CALL_ORDER:
            namespace = {**function.__globals__, **done}
            copy = types.FunctionType(function.__code__, namespace, function.__name__, function.__defaults__)
            done[function.__name__] = numba.njit(cache=True, nogil=True)(copy)
        _KERNEL.append(done[offset_query_kernel.__name__])
    return _KERNEL[0]
