"""Escapes: the documented perturbation that restarts a stalled free-contact grasp.

A grasp the step rule has stalled (:mod:`graspqp.refinement.step_rule`) is at a point from which no
step along the law's direction is acceptable: both contacts on one face (K = 0 and ‖f‖ = 2,
the start Theorem 1 excludes), contacts in a concavity, or a crease the law keeps pushing
against. The law, built from local measurements only, cannot leave it; the escape moves one
contact and the refinement starts afresh (τ = 1, a new progress mark), keeping the best grasp so far.

Escape e (0, 1, 2, ...) of a grasp with contacts x₁ … x_k and outward normals n̂ᵢ. Odd
escapes of two-contact grasps start afresh: a pinch on the line through the object's centroid
c along a seeded random unit direction d̂, the two contacts where c ± t d̂ (t > 0) leave the
surface (both found by the same sphere tracing). Even escapes (and every escape for k > 2):

1. the anchor is contact a = e mod k; the moved contact is b = (a + 1) mod k;
2. **antipodal shot**: x_b ← the point where the line x_a − t n̂_a (t > 0), the anchor's
   inward normal, leaves the surface on the far side: found by sphere tracing from the far end
   x_a − D n̂_a (D = 2 × the bounds' diagonal) towards x_a with steps of the signed distance,
   then projected onto the surface. A pinch along the anchor's normal is what a two-finger
   grasp of a convex object ends as, so the restart starts near-antipodal;
3. if that moves x_b by less than 1 % of L (the stalled grasp was already near-antipodal,
   e.g. stuck at a crease), the anchor is first moved by a seeded random tangent step of
   (0.05 + 0.05 e) L and projected, then the shot is taken from there.

Escapes never run on hands (a hand cannot jump); for them a stall ends the trial.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..surfaces.base import Surface

__all__ = ["antipodal_shot", "escape_contacts"]

Array = NDArray[np.float64]


def antipodal_shot(surface: Surface, origin: Array, inward: Array, iterations: int = 200) -> Array:
    """(3,) the far-side point where the ray ``origin + t · inward`` (t > 0) leaves the surface.

    Sphere tracing from ``origin + D · inward`` back towards ``origin``: each step moves by the
    signed distance (at least 1e-6 D), stopping at the first point within 1e-9 D of the
    surface; the result is projected onto the surface. Returns ``origin``'s projection when the
    ray meets nothing before reaching it.
    """
    bounds = np.asarray(surface.bounds, dtype=np.float64)
    reach = 2.0 * float(np.linalg.norm(bounds[1] - bounds[0]))
    direction = -inward / max(float(np.linalg.norm(inward)), 1e-300)
    point = origin - reach * direction
    travelled = 0.0
    for _ in range(iterations):
        gap = float(surface.signed_distance(point[None])[0])
        if gap <= 1e-9 * reach:
            break
        move = max(gap, 1e-6 * reach)
        travelled += move
        if travelled >= reach:
            return surface.project(origin[None])[0]
        point = point + move * direction
    return surface.project(point[None])[0]


def escape_contacts(surface: Surface, points: Array, normals: Array, tangents: Array, attempt: int,
                    length_scale: float, rng: np.random.Generator) -> Array:
    """(k, 3) the contacts after escape ``attempt`` (see the module docstring).

    Args:
        points: (k, 3) current contacts (fingertip centres on the surface).
        normals: (k, 3) their outward normals; tangents: (k, 2, 3) their tangent frames.
        attempt: e, the escape's index for this grasp.
        length_scale: L (m).
        rng: the generator for step 3 (seeded per grasp by the caller).
    """
    count = points.shape[0]
    anchor, moved = attempt % count, (attempt + 1) % count
    new = points.copy()
    if attempt % 2 == 1 and count == 2:
        # Odd escapes: a fresh pinch through the centroid along a seeded random direction.
        direction = rng.normal(size=3)
        direction /= float(np.linalg.norm(direction))
        centre = np.asarray(surface.centroid, dtype=np.float64)
        new[0] = antipodal_shot(surface, centre - direction * 1e-9, -direction)
        new[1] = antipodal_shot(surface, centre + direction * 1e-9, direction)
        return new
    origin, inward = points[anchor], -normals[anchor]
    shot = antipodal_shot(surface, origin, inward)
    if float(np.linalg.norm(shot - points[moved])) < 0.01 * length_scale:
        angle = rng.uniform(0.0, 2.0 * np.pi)
        kick = (0.05 + 0.05 * attempt) * length_scale
        step = kick * (np.cos(angle) * tangents[anchor, 0] + np.sin(angle) * tangents[anchor, 1])
        query = surface.query((origin + step)[None])
        new[anchor] = query.point[0]
        shot = antipodal_shot(surface, query.point[0], -query.normal[0])
    new[moved] = shot
    return new
