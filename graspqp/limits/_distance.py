"""Exact distances between a box (a hand body) and an analytic convex object.

FCL's GJK stops early on curved shapes (measured on box/sphere pairs: distance errors up
to 1e-4 m and witness normals off by up to 0.03 rad), and alternating projections
converge slowly exactly where it matters (a box face a few millimetres from a curved
side contracts by R/(R + d) per iteration). So the distance between a box B and an
object O outside it is polished by projected Newton on

    f(y) = dist_O(t + R y),   y ∈ [−e/2, e/2]   (box-local coordinates),

a convex function of y with gradient Rᵀ n̂ and Hessian Rᵀ H R, where H is the Hessian of
the object's distance field at x = t + R y (available in closed form for spheres,
cylinders and boxes: (1/d)(I − n̂n̂ᵀ) about a point, the curvature terms of a circle or
a line about an edge, 0 over a face). Each field answers ``closest(x)`` and
``hessian(x, p, d, n)``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["field_for", "polish_box_distance"]


class _Field:
    """Shared helpers of the distance fields."""

    def signed_point(self, x: Array) -> tuple[float, Array]:
        """(signed distance, outward normal) of one point."""
        values, normals = self.signed(x[None, :])
        return float(values[0]), normals[0]


class _SphereField(_Field):
    def __init__(self, centre: Array, radius: float) -> None:
        self.centre, self.radius = centre, radius

    def closest(self, x: Array) -> Array:
        offset = x - self.centre
        return self.centre + offset * (self.radius / max(math.sqrt(float(offset @ offset)), 1e-300))

    def hessian(self, x: Array, p: Array, d: float, n: Array) -> Array:
        return (np.eye(3) - np.outer(n, n)) / (d + self.radius)

    def signed(self, points: Array) -> tuple[Array, Array]:
        offset = points - self.centre
        length = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        normal = offset / np.maximum(length, 1e-300)[:, None]
        return length - self.radius, normal


class _CylinderField(_Field):
    """Solid cylinder with axis z: side, caps and rims."""

    def __init__(self, centre: Array, radius: float, height: float) -> None:
        self.centre, self.radius, self.half = centre, radius, height / 2.0

    def closest(self, x: Array) -> Array:
        offset = x - self.centre
        radial = math.hypot(offset[0], offset[1])
        scale = 1.0 if radial <= self.radius else self.radius / radial
        axial = min(max(float(offset[2]), -self.half), self.half)
        return self.centre + np.array([offset[0] * scale, offset[1] * scale, axial])

    def hessian(self, x: Array, p: Array, d: float, n: Array) -> Array:
        offset = x - self.centre
        radial = math.hypot(offset[0], offset[1])
        if radial <= 1e-300:
            return np.zeros((3, 3))
        outside_radially = radial > self.radius
        beyond_cap = abs(offset[2]) > self.half
        around = np.array([-offset[1] / radial, offset[0] / radial, 0.0])
        H = np.zeros((3, 3))
        if outside_radially:
            # Distance to the side line or the rim circle: curvature around the axis.
            H += (float(n[0] * offset[0] + n[1] * offset[1]) / radial / radial) * np.outer(around, around)
        if outside_radially and beyond_cap:
            # Rim: distance to a circle also curves in the meridian plane: m = ê_θ × n̂.
            meridian = np.array([around[1] * n[2], -around[0] * n[2], around[0] * n[1] - around[1] * n[0]])
            H += np.outer(meridian, meridian) / d
        return H

    def signed_point(self, x: Array) -> tuple[float, Array]:
        """(signed distance, outward normal) of one point (scalar fast path of :meth:`signed`)."""
        ox, oy, oz = float(x[0] - self.centre[0]), float(x[1] - self.centre[1]), float(x[2] - self.centre[2])
        radial = math.hypot(ox, oy)
        cx, cy = (ox / radial, oy / radial) if radial > 1e-300 else (1.0, 0.0)
        gap_r, gap_z = radial - self.radius, abs(oz) - self.half
        up = 1.0 if oz >= 0 else -1.0
        if gap_r > 0 or gap_z > 0:
            out_r, out_z = max(gap_r, 0.0), max(gap_z, 0.0)
            length = math.hypot(out_r, out_z)
            n_r, n_z = out_r / length, out_z / length * up
            return length, np.array([n_r * cx, n_r * cy, n_z])
        if gap_r >= gap_z:
            return gap_r, np.array([cx, cy, 0.0])
        return gap_z, np.array([0.0, 0.0, up])

    def signed(self, points: Array) -> tuple[Array, Array]:
        # Kept to a few whole-array operations: this runs for 8 box corners per body per step.
        offset = points - self.centre
        ox, oy, oz = offset[:, 0], offset[:, 1], offset[:, 2]
        radial = np.sqrt(ox * ox + oy * oy)
        safe = np.where(radial > 1e-300, radial, 1.0)
        cx = np.where(radial > 1e-300, ox / safe, 1.0)
        cy = oy / safe
        gap_r = radial - self.radius
        gap_z = np.abs(oz) - self.half
        up = np.sign(oz) + (oz == 0)
        out_r = np.maximum(gap_r, 0.0)
        out_z = np.maximum(gap_z, 0.0)
        out_length = np.sqrt(out_r * out_r + out_z * out_z)
        outside = out_length > 0
        inside_side = gap_r >= gap_z
        length = np.where(outside, out_length, 1.0)
        n_r = np.where(outside, out_r / length, inside_side * 1.0)
        n_z = np.where(outside, out_z / length, (~inside_side) * 1.0) * up
        distance = np.where(outside, out_length, np.maximum(gap_r, gap_z))
        return distance, np.stack([n_r * cx, n_r * cy, n_z], axis=1)


class _BoxField(_Field):
    """Solid axis-aligned box: faces (flat), edges (distance to a line), corners (a point)."""

    def __init__(self, centre: Array, half: Array) -> None:
        self.centre, self.half = centre, half

    def closest(self, x: Array) -> Array:
        return self.centre + np.clip(x - self.centre, -self.half, self.half)

    def hessian(self, x: Array, p: Array, d: float, n: Array) -> Array:
        offset = x - self.centre
        clamped = np.abs(offset) > self.half
        count = int(clamped.sum())
        if count <= 1:
            return np.zeros((3, 3))
        free = np.diag((~clamped).astype(np.float64))  # along an edge, the free axis
        return (np.eye(3) - np.outer(n, n) - free) / d

    def signed(self, points: Array) -> tuple[Array, Array]:
        offset = points - self.centre
        excess = np.abs(offset) - self.half
        outside = np.maximum(excess, 0.0)
        out_length = np.sqrt(np.einsum("ij,ij->i", outside, outside))
        is_out = out_length > 0
        sign = np.where(offset >= 0, 1.0, -1.0)
        normal = np.zeros_like(offset)
        normal[is_out] = (outside[is_out] * sign[is_out]) / out_length[is_out, None]
        rows = np.flatnonzero(~is_out)
        axis = np.argmax(excess[rows], axis=1)
        normal[rows, axis] = sign[rows, axis]
        distance = np.where(is_out, out_length, np.max(excess, axis=1))
        return distance, normal


class _EllipsoidField(_Field):
    """Ellipsoid: closest point by its own Newton iteration, Hessian by differences of n̂."""

    def __init__(self, surface: Any) -> None:
        self.surface = surface
        self.centre = np.asarray(surface.center, dtype=np.float64)

    def closest(self, x: Array) -> Array:
        return self.centre + self.surface._closest((x - self.centre)[None, :])[0]

    def hessian(self, x: Array, p: Array, d: float, n: Array) -> Array:
        step = 1e-6 * max(d, 1e-3)
        columns = []
        for axis in np.eye(3):
            plus, minus = x + step * axis, x - step * axis
            n_plus = plus - self.closest(plus)
            n_minus = minus - self.closest(minus)
            columns.append((n_plus / np.linalg.norm(n_plus) - n_minus / np.linalg.norm(n_minus)) / (2 * step))
        H = np.column_stack(columns)
        return (H + H.T) / 2.0

    def signed(self, points: Array) -> tuple[Array, Array]:
        answer = self.surface.query(points)
        return answer.distance, answer.normal


def field_for(shape: Any):
    """The distance field of an analytic surface's object, or None if not analytic."""
    from ..surfaces.analytic import Box, Cylinder, Ellipsoid, Sphere

    centre = np.asarray(getattr(shape, "center", np.zeros(3)), dtype=np.float64)
    if isinstance(shape, Sphere):
        return _SphereField(centre, shape.radius)
    if isinstance(shape, Cylinder):
        return _CylinderField(centre, shape.radius, shape.height)
    if isinstance(shape, Box):
        return _BoxField(centre, shape.half_extents)
    if isinstance(shape, Ellipsoid):
        return _EllipsoidField(shape)
    return None


def polish_box_distance(
    field: Any,
    rotation: Array,
    translation: Array,
    half: Array,
    start: Array,
    tolerance: float = 1e-12,
    iterations: int = 30,
) -> tuple[float, Array, Array] | None:
    """(d, body point, object point) of a box clear of a convex object, by projected Newton.

    Args:
        field: the object's distance field (:func:`field_for`).
        rotation, translation: the box pose; half: its half side lengths.
        start: (3,) a world point of the box near the closest one (FCL's witness).

    Returns:
        the exact pair, or None if the iteration met the object (the box touches or
        penetrates it: the caller keeps FCL's signed answer).
    """
    low = -half
    y = np.minimum(np.maximum(rotation.T @ (start - translation), low), half)
    x = translation + rotation @ y
    p = field.closest(x)
    gap = x - p
    d = math.sqrt(float(gap @ gap))
    for _ in range(iterations):
        if d <= 1e-12:
            return None
        n = gap / d
        gradient = rotation.T @ n
        # Coordinates held at a bound by a gradient pushing outwards are fixed.
        free = [
            not ((y[i] <= low[i] + 1e-15 and gradient[i] > 0.0) or (y[i] >= half[i] - 1e-15 and gradient[i] < 0.0))
            for i in range(3)
        ]
        count = sum(free)
        if count == 0:
            break
        H = rotation.T @ field.hessian(x, p, d, n) @ rotation
        # Flat directions (a face over a face) have zero curvature and zero gradient: the
        # small ridge only keeps the solve defined there.
        ridge = 1e-9 / max(d, 1e-9)
        step = np.zeros(3)
        if count == 3:
            H[0, 0] += ridge
            H[1, 1] += ridge
            H[2, 2] += ridge
            step = -np.linalg.solve(H, gradient)
        else:
            index = [i for i in range(3) if free[i]]
            if count == 1:
                i = index[0]
                step[i] = -gradient[i] / (H[i, i] + ridge)
            else:
                i, j = index
                a, b, c = H[i, i] + ridge, H[i, j], H[j, j] + ridge
                det = a * c - b * b
                step[i] = -(c * gradient[i] - b * gradient[j]) / det
                step[j] = -(a * gradient[j] - b * gradient[i]) / det
        # Backtracking on the projected step: f is convex, so this terminates.
        scale = 1.0
        for _ in range(40):
            y_new = np.minimum(np.maximum(y + scale * step, low), half)
            x_new = translation + rotation @ y_new
            p_new = field.closest(x_new)
            gap_new = x_new - p_new
            d_new = math.sqrt(float(gap_new @ gap_new))
            if d_new <= d + 1e-15:
                break
            scale *= 0.5
        else:
            break
        moved = float(np.max(np.abs(y_new - y)))
        y, x, p, gap, d = y_new, x_new, p_new, gap_new, d_new
        if moved <= tolerance:
            break
    if d <= 1e-12:
        return None
    return d, x, p
