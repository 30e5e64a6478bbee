"""One query point's answer on S_rho from its closest mesh point: the arithmetic both query paths share.

Given a query point x, its closest mesh point p on triangle ``face`` (in ``region`` of it,
:mod:`graspqp.geometry.triangles`) and that face's table row, the answer is (see
:mod:`graspqp.surfaces.offset`)::

    n̂ = ±(x − p)/‖x − p‖  (+ when (x − p)·ñ ≥ 0 for the feature's pseudonormal ñ),
    point = p + ρ n̂,   distance = ±‖x − p‖ − ρ,

with n̂ = ñ and distance = −ρ on the mesh itself (‖x − p‖ ≤ ``on_surface``, p snapped to the
vertex or edge it lies on), and the tangent frame and curvature of the feature's kind.

The functions are plain float arithmetic on indexable rows, so that the Python path of
:meth:`OffsetSurface.query <graspqp.surfaces.OffsetSurface.query>` (lists) and its compiled
kernel (:mod:`graspqp.surfaces.mesh_bvh`, numpy rows under numba) run the very same
operations in the same order and give bit-identical answers for the same closest point.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..geometry.triangles import FACE_REGION, snap_region
from .base import SurfacePoint
from .offset_tables import KIND_FLAT, KIND_SPHERE

__all__ = ["ANSWER_WIDTH", "frame_and_curvature", "offset_answer", "snapped_feature", "surface_points"]

#: Entries of one answer: point (3), contact (3), normal (3), t₁ (3), t₂ (3), K (4, row-major), distance, face.
ANSWER_WIDTH = 21


def frame_and_curvature(
    nx: float, ny: float, nz: float, kind: float, ex: float, ey: float, ez: float, inverse_rho: float
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """(t₁, t₂, K₁₁, K₁₂, K₂₁, K₂₂) for the unit normal n̂ over a feature of ``kind`` with axis ẽ.

    t₁ = e × n̂ / ‖e × n̂‖ for the coordinate axis e least aligned with n̂ (as
    :func:`~graspqp.surfaces.base.tangent_frame` does), t₂ = n̂ × t₁; K = 0 (flat),
    I/ρ (sphere) or (I₂ − ẽẽᵀ)/ρ with ẽ the axis in (t₁, t₂) (line).
    """
    ax_, ay_, az_ = abs(nx), abs(ny), abs(nz)
    if ax_ <= ay_ and ax_ <= az_:
        t1x, t1y, t1z = 0.0, -nz, ny
    elif ay_ <= az_:
        t1x, t1y, t1z = nz, 0.0, -nx
    else:
        t1x, t1y, t1z = -ny, nx, 0.0
    length = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x, t1y, t1z = t1x / length, t1y / length, t1z / length
    t2x, t2y, t2z = ny * t1z - nz * t1y, nz * t1x - nx * t1z, nx * t1y - ny * t1x
    if kind == KIND_FLAT:
        k11 = k12 = k22 = 0.0
    elif kind == KIND_SPHERE:
        k11, k12, k22 = inverse_rho, 0.0, inverse_rho
    else:
        e1 = ex * t1x + ey * t1y + ez * t1z
        e2 = ex * t2x + ey * t2y + ez * t2z
        k11, k12, k22 = (1.0 - e1 * e1) * inverse_rho, -e1 * e2 * inverse_rho, (1.0 - e2 * e2) * inverse_rho
    return t1x, t1y, t1z, t2x, t2y, t2z, k11, k12, k12, k22


def snapped_feature(x: float, y: float, z: float, face: int, row: Any, px: float, py: float, pz: float,
                    region: int, on_surface: float) -> tuple[int, float]:
    """(feature id holding p, ‖x − p‖): on the mesh itself (‖x − p‖ ≤ ``on_surface``) p is
    snapped to its vertex or edge first, so the pseudonormal does not depend on which
    neighbouring triangle answered."""
    dx, dy, dz = x - px, y - py, z - pz
    gap = math.sqrt(dx * dx + dy * dy + dz * dz)
    if gap <= on_surface:
        region = snap_region(px, py, pz, row, on_surface)
    feature = face if region == FACE_REGION else int(row[23 + region])
    return feature, gap


def offset_answer(x: float, y: float, z: float, face: int, px: float, py: float, pz: float, gap: float,
                  feature_row: Any, rho: float, inverse_rho: float, on_surface: float) -> tuple[float, ...]:
    """The :data:`ANSWER_WIDTH` entries of one point's answer (module docstring); ``feature_row``
    = (ñ, kind, ẽ) of the feature :func:`snapped_feature` named, ``gap`` = ‖x − p‖."""
    qx, qy, qz, kind, ex, ey, ez = feature_row[0], feature_row[1], feature_row[2], feature_row[3], \
        feature_row[4], feature_row[5], feature_row[6]
    dx, dy, dz = x - px, y - py, z - pz
    if gap > on_surface:
        side = 1.0 if dx * qx + dy * qy + dz * qz >= 0.0 else -1.0
        scale = side / gap
        nx, ny, nz = dx * scale, dy * scale, dz * scale
        distance = side * gap - rho
    else:
        nx, ny, nz = qx, qy, qz
        distance = -rho
    t1x, t1y, t1z, t2x, t2y, t2z, k11, k12, k21, k22 = frame_and_curvature(nx, ny, nz, kind, ex, ey, ez,
                                                                           inverse_rho)
    return (px + rho * nx, py + rho * ny, pz + rho * nz, px, py, pz, nx, ny, nz, t1x, t1y, t1z, t2x, t2y, t2z,
            k11, k12, k21, k22, distance, float(face))


def surface_points(table: NDArray[np.float64]) -> SurfacePoint:
    """The SurfacePoint of (N, ANSWER_WIDTH) answers (:mod:`~graspqp.surfaces.offset_point`)."""
    return SurfacePoint(
        point=table[:, 0:3],
        contact=table[:, 3:6],
        normal=table[:, 6:9],
        tangent1=table[:, 9:12],
        tangent2=table[:, 12:15],
        curvature=table[:, 15:19].reshape(-1, 2, 2),
        distance=table[:, 19],
        feature=table[:, 20].astype(np.int64),
    )
