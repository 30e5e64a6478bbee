"""Creases of the offset surface: a fingertip in a groove, and the equilibrium it can hold.

Where two faces of a mesh meet at a concave (reflex) edge, the offset sheets of the two faces
intersect: S_ρ has a crease there and its normal jumps from n̂_a to n̂_b (the sheets' normals).
A fingertip centre *on* the crease touches both faces at once, at x − ρ n̂_a and x − ρ n̂_b, and
the frictionless force it can apply is any positive combination of the two face normals; a
unit force therefore has a direction on the arc

    n̂(θ) = cos θ · â + sin θ · b̂',    0 ≤ θ ≤ Θ = ∠(n̂_a, n̂_b),                    (C1)

with â = n̂_a and b̂' the unit component of n̂_b orthogonal to n̂_a, and its line of action
passes through the fingertip centre x (both face normals do). Unit frictionless equilibrium
(Definition 1) for such a contact means: for some θ on (C1), Σ n̂ᵢ = 0 and Σ rᵢ × n̂ᵢ = 0 with
rᵢ the fingertip centres about their centroid.

Detecting a crease needs no extra query: S_ρ curves by at most 1/ρ over convex features (a
cylinder of radius ρ about a convex edge, a sphere about a vertex), so along a move of
length s the normal turns by at most s/ρ. A turn larger than ``1.5 s/ρ + 1e-6`` rad between
consecutive iterates is a crease between them (:func:`crossed_crease`).

The fixed step chatters across such creases (measured on the tuning scans: 4–13 % of the
last 200 steps of the non-converged runs cross one, against 0–5 % in converged runs): the law
drives the contact into the groove from both sides, and no point of either sheet is an
equilibrium. A fingertip may also touch three or more faces (a pocket): its force directions
are then the cone of their normals. :func:`pocket_equilibrium` evaluates the generalized
residuals over those cones (:func:`cone_direction`), :func:`crease_frames` gives the frame in
which a contact held in a crease slides along it; what a fingertip touches comes from
:meth:`graspqp.surfaces.Surface.touching` (:func:`offset_touching` on meshes).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._linalg import cross
from ..geometry.triangles import closest_on_triangle

if TYPE_CHECKING:
    from .offset import OffsetSurface

__all__ = ["cone_direction", "crease_frames", "crossed_crease", "offset_touching", "pocket_equilibrium"]

Array = NDArray[np.float64]


def crossed_crease(before: Array, after: Array, normals_before: Array, normals_after: Array,
                   radius: float) -> NDArray[np.bool_]:
    """(…,) True where a move from ``before`` to ``after`` turned the normal by more than a
    convex feature of S_ρ can: angle > 1.5 ‖after − before‖ / ρ + 1e-6 (arrays (…, 3))."""
    if radius <= 0.0:
        return np.zeros(before.shape[:-1], dtype=bool)
    cosine = np.clip(np.sum(normals_before * normals_after, axis=-1), -1.0, 1.0)
    moved = np.linalg.norm(after - before, axis=-1)
    return np.arccos(cosine) > 1.5 * moved / radius + 1e-6


def crease_frames(normals: Array, sheet_a: Array, sheet_b: Array) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Tangent frames for contacts held on creases, and which of them slide along the crease.

    For a chosen normal n̂ strictly inside its arc (C1) the contact stays in the groove: its
    motion is restricted to the crease line ê = (n̂_a × n̂_b)/‖n̂_a × n̂_b‖ (the intersection of
    the two offset sheets, straight, so K = 0 along it), with the frame t₁ = ê, t₂ = n̂ × ê. At an
    end of the arc the optimal normal is one sheet's own, and the contact is free to leave onto
    that sheet (``sliding`` False).

    Args:
        normals: (N, 3) chosen normals; sheet_a, sheet_b: (N, 3) the two sheets' normals.

    Returns:
        ((N, 3) t₁, (N, 3) t₂, (N,) sliding).
    """
    line = cross(sheet_a, sheet_b)  # component-wise: np.cross's arithmetic without its ~20 µs of set-up
    length = np.linalg.norm(line, axis=1)
    line = line / np.where(length > 1e-12, length, 1.0)[:, None]
    gap_a = np.arccos(np.clip(np.sum(normals * sheet_a, axis=1), -1.0, 1.0))
    gap_b = np.arccos(np.clip(np.sum(normals * sheet_b, axis=1), -1.0, 1.0))
    sliding = (length > 1e-12) & (gap_a > 1e-9) & (gap_b > 1e-9)
    # ê ⊥ n̂ exactly: n̂ lies in the plane of n̂_a and n̂_b, which ê is normal to.
    return line, cross(normals, line), sliding


def cone_direction(sheets: Array, target: Array) -> tuple[Array, NDArray[np.bool_]]:
    """The unit force direction in the cone of ``sheets`` (p, 3) nearest ``target``, and its support.

    A fingertip touching p faces at once pushes along n̂ = v/‖v‖, v = Σ λⱼ n̂ⱼ, λ ≥ 0 (the arc (C1)
    for p = 2). The v nearest the direction t solves the non-negative least squares
    min ‖A λ − t‖, A = (n̂₁ … n̂_p); if t points away from the whole cone the sheet with the
    largest n̂ⱼ·t is taken.
    """
    from scipy.optimize import nnls

    weights, _ = nnls(sheets.T, target)
    vector = sheets.T @ weights
    length = float(np.linalg.norm(vector))
    if length <= 1e-12:
        best = int(np.argmax(sheets @ target))
        support = np.zeros(sheets.shape[0], dtype=bool)
        support[best] = True
        return sheets[best].copy(), support
    return vector / length, weights > 1e-12 * max(1.0, float(weights.max()))


def pocket_equilibrium(points: Array, normals: Array, sheets: list[Array | None], length_scale: float,
                       rounds: int = 4) -> tuple[float, float, Array, list[NDArray[np.bool_] | None]]:
    """Generalized residuals of one grasp whose fingertips may touch several sheets each.

    ``sheets[i]`` is None for a contact on one sheet (its normal is kept) or the (p, 3) normals
    it touches (:meth:`graspqp.surfaces.Surface.touching`). Two contacts: each cone
    contact takes the cone direction nearest ±u (u along the centre line), the exact test;
    otherwise (and when that leaves a larger residual) block-coordinate descent on ‖f‖:
    contact i takes :func:`cone_direction` of its sheets towards −Σ_{j≠i} n̂ⱼ, ``rounds`` times.

    Returns:
        (‖f‖, ‖m‖/L, (k, 3) chosen normals, per contact the support of its cone or None).
    """
    if len(sheets) == 2:
        # Two fingertips are in frictionless equilibrium iff the line between their centres
        # lies in both normal cones: each takes the cone direction nearest ±u, u the unit
        # vector from the other centre to its own (this zeroes f and m together when possible).
        line = points[0] - points[1]
        unit = line / max(float(np.linalg.norm(line)), 1e-300)
        aligned = normals.copy()
        aligned_support: list[NDArray[np.bool_] | None] = [None, None]
        for i, (cone, target) in enumerate(zip(sheets, (unit, -unit))):
            if cone is not None:
                aligned[i], aligned_support[i] = cone_direction(cone, target)
        first = _residuals(points, aligned, length_scale)
        if max(first) <= 0.0 or all(cone is not None for cone in sheets):
            return first[0], first[1], aligned, aligned_support
    chosen = normals.copy()
    support: list[NDArray[np.bool_] | None] = [None] * len(sheets)
    for _ in range(rounds):
        for i, cone in enumerate(sheets):
            if cone is None:
                continue
            rest = chosen.sum(axis=0) - chosen[i]
            norm_rest = float(np.linalg.norm(rest))
            target = -rest / norm_rest if norm_rest > 1e-15 else chosen[i]
            chosen[i], support[i] = cone_direction(cone, target)
    force, moment = _residuals(points, chosen, length_scale)
    if len(sheets) == 2 and max(first) < max(force, moment):
        return first[0], first[1], aligned, aligned_support
    return force, moment, chosen, support


def _residuals(points: Array, normals: Array, length_scale: float) -> tuple[float, float]:
    """(‖Σ n̂ᵢ‖, ‖Σ rᵢ × n̂ᵢ‖ / L) with rᵢ about the centres' centroid."""
    positions = points - points.mean(axis=0)
    force = float(np.linalg.norm(normals.sum(axis=0)))
    return force, float(np.linalg.norm(cross(positions, normals).sum(axis=0))) / length_scale


def offset_touching(surface: "OffsetSurface", point: Array, tolerance: float) -> tuple[Array, Array] | None:
    """Every triangle of ``surface``'s mesh within ρ + ``tolerance`` of the centre ``point``.

    FCL's BVH collides a sphere of radius ρ + tolerance with the mesh (all contacts); each
    triangle found is re-measured with the exact point–triangle distance, and the closest points
    within reach give normals (x − p)/‖x − p‖, merged when closer than 1e-6 rad (triangles
    sharing the edge or vertex that holds the closest point give one normal).

    Returns:
        ((m, 3) contact points, (m, 3) normals), or None when nothing is within reach.
    """
    fcl = surface._fcl
    centre = np.asarray(point, dtype=np.float64).reshape(3)
    x, y, z = centre.tolist()
    reach = surface.fingertip_radius + float(tolerance)
    probe = fcl.CollisionObject(fcl.Sphere(reach), fcl.Transform(centre))
    request = fcl.CollisionRequest(num_max_contacts=256, enable_contact=True)
    result = fcl.CollisionResult()
    fcl.collide(surface._bvh_object, probe, request, result)
    table = surface._face_table
    faces = sorted({int(c.b1) for c in result.contacts if 0 <= int(c.b1) < table.shape[0]})
    contacts: list[list[float]] = []
    normals: list[list[float]] = []
    for face in faces:
        px, py, pz, _ = closest_on_triangle(x, y, z, table[face].tolist())
        gap = math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2)
        if gap > reach or gap <= 1e-12 * surface._scale:
            continue
        normal = [(x - px) / gap, (y - py) / gap, (z - pz) / gap]
        if all(normal[0] * n[0] + normal[1] * n[1] + normal[2] * n[2] < 1.0 - 5e-13 for n in normals):
            contacts.append([px, py, pz])
            normals.append(normal)
    if not normals:
        return None
    return np.array(contacts), np.array(normals)
