"""Closest points of triangles, on floats: the point-triangle kernel of the offset-surface queries.

A triangle (a, b, c) is given as a *row* whose first twelve entries are
(a, b − a, c − a, |b − a|², (b − a)·(c − a), |c − a|²) (more entries may follow: the offset
surface's face table appends its own). The closest point lies in one of seven *regions*.
"""

from __future__ import annotations

__all__ = ["FACE_REGION", "closest_on_triangle", "snap_region"]

#: Regions of a triangle (v0, v1, v2) holding its closest point: 0 = face interior,
#: 1..3 = edges (v0 v1), (v1 v2), (v2 v0), 4..6 = vertices v0, v1, v2.
FACE_REGION = 0


def closest_on_triangle(
    x: float, y: float, z: float, row: list[float]
) -> tuple[float, float, float, int]:
    """Closest point of one triangle to (x, y, z) and the region holding it.

    ``row`` = (a, b − a, c − a, |b − a|², (b − a)·(c − a), |c − a|², ...) of the triangle.
    Ericson, Real-Time Collision Detection, 5.1.5, with d3..d6 expressed through the
    precomputed dot products.
    """
    ax, ay, az, bx, by, bz, cx, cy, cz, bb, bc, cc = row[:12]
    px, py, pz = x - ax, y - ay, z - az
    d1 = bx * px + by * py + bz * pz
    d2 = cx * px + cy * py + cz * pz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az, 4
    d3 = d1 - bb
    d4 = d2 - bc
    if d3 >= 0.0 and d4 <= d3:
        return ax + bx, ay + by, az + bz, 5
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        s = d1 / (d1 - d3)
        return ax + s * bx, ay + s * by, az + s * bz, 1
    d5 = d1 - bc
    d6 = d2 - cc
    if d6 >= 0.0 and d5 <= d6:
        return ax + cx, ay + cy, az + cz, 6
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        return ax + t * cx, ay + t * cy, az + t * cz, 3
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 >= d3 and d5 >= d6:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        s = 1.0 - t
        return ax + s * bx + t * cx, ay + s * by + t * cy, az + s * bz + t * cz, 2
    inverse = 1.0 / (va + vb + vc)
    s = vb * inverse
    t = vc * inverse
    return ax + s * bx + t * cx, ay + s * by + t * cy, az + s * bz + t * cz, FACE_REGION


def snap_region(px: float, py: float, pz: float, row: list[float], tolerance: float) -> int:
    """The region of a triangle holding p, counting p within ``tolerance`` of a vertex or an
    edge as on it (vertices first)."""
    ax, ay, az, bx, by, bz, cx, cy, cz = row[:9]
    corners = ((ax, ay, az), (ax + bx, ay + by, az + bz), (ax + cx, ay + cy, az + cz))
    for k, (vx, vy, vz) in enumerate(corners):
        if (px - vx) ** 2 + (py - vy) ** 2 + (pz - vz) ** 2 <= tolerance * tolerance:
            return 4 + k
    for k in range(3):
        (ux, uy, uz), (wx, wy, wz) = corners[k], corners[(k + 1) % 3]
        ex, ey, ez = wx - ux, wy - uy, wz - uz
        t = ((px - ux) * ex + (py - uy) * ey + (pz - uz) * ez) / (ex * ex + ey * ey + ez * ez)
        t = min(max(t, 0.0), 1.0)
        if (px - ux - t * ex) ** 2 + (py - uy - t * ey) ** 2 + (pz - uz - t * ez) ** 2 <= tolerance * tolerance:
            return 1 + k
    return FACE_REGION
