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


Vec = tuple[float, float, float]
Mat = tuple[float, float, float, float, float, float, float, float, float]  # row-major 3 x 3

_ZERO3x3: Mat = (0.0,) * 9


class _Field:
    """Shared helpers of the distance fields.

    The Newton polish runs on Python floats (:meth:`closest3`, :meth:`hessian3`): on
    3-vectors each numpy call costs ~1-7 µs, several times the arithmetic. Fields with a
    closed form implement those two; the array methods :meth:`closest` and
    :meth:`hessian` wrap them (one formula per field). A field without a scalar form
    (the ellipsoid) implements the array methods and inherits scalar wrappers of them.
    """

    def signed_point(self, x: Array) -> tuple[float, Array]:
        """(signed distance, outward normal) of one point."""
        values, normals = self.signed(x[None, :])
        return float(values[0]), normals[0]

    def closest3(self, x: Vec) -> Vec:
        """The object point closest to x, on floats."""
        return tuple(self.closest(np.array(x)).tolist())  # type: ignore[return-value]

    def hessian3(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        """The distance field's Hessian at x (p its closest point, d = |x − p|, n̂), row-major."""
        return tuple(self.hessian(np.array(x), np.array(p), d, np.array(n)).ravel().tolist())  # type: ignore[return-value]

    def closest(self, x: Array) -> Array:
        return np.array(self.closest3(tuple(x.tolist())))

    def hessian(self, x: Array, p: Array, d: float, n: Array) -> Array:
        return np.array(self.hessian3(tuple(x.tolist()), tuple(p.tolist()), d, tuple(n.tolist()))).reshape(3, 3)


class _SphereField(_Field):
    def __init__(self, centre: Array, radius: float) -> None:
        self.centre, self.radius = centre, radius
        self._c = tuple(float(v) for v in centre)

    def closest3(self, x: Vec) -> Vec:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        scale = self.radius / max(math.sqrt(o0 * o0 + o1 * o1 + o2 * o2), 1e-300)
        return (c0 + o0 * scale, c1 + o1 * scale, c2 + o2 * scale)

    def hessian3(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        k = 1.0 / (d + self.radius)
        n0, n1, n2 = n
        return ((1.0 - n0 * n0) * k, -n0 * n1 * k, -n0 * n2 * k,
                -n1 * n0 * k, (1.0 - n1 * n1) * k, -n1 * n2 * k,
                -n2 * n0 * k, -n2 * n1 * k, (1.0 - n2 * n2) * k)

    def signed(self, points: Array) -> tuple[Array, Array]:
        offset = points - self.centre
        length = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        normal = offset / np.maximum(length, 1e-300)[:, None]
        return length - self.radius, normal


class _CylinderField(_Field):
    """Solid cylinder with axis z: side, caps and rims."""

    def __init__(self, centre: Array, radius: float, height: float) -> None:
        self.centre, self.radius, self.half = centre, radius, height / 2.0
        self._c = tuple(float(v) for v in centre)

    def closest3(self, x: Vec) -> Vec:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        radial = math.hypot(o0, o1)
        scale = 1.0 if radial <= self.radius else self.radius / radial
        axial = min(max(o2, -self.half), self.half)
        return (c0 + o0 * scale, c1 + o1 * scale, c2 + axial)

    def hessian3(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        radial = math.hypot(o0, o1)
        if radial <= 1e-300:
            return _ZERO3x3
        outside_radially = radial > self.radius
        if not outside_radially:
            return _ZERO3x3
        # Distance to the side line or the rim circle: curvature around the axis (ê_θ).
        a0, a1 = -o1 / radial, o0 / radial
        k = (n[0] * o0 + n[1] * o1) / radial / radial
        h00, h01, h11 = k * a0 * a0, k * a0 * a1, k * a1 * a1
        h02 = h12 = h22 = 0.0
        if abs(o2) > self.half:
            # Rim: distance to a circle also curves in the meridian plane: m = ê_θ × n̂.
            m0, m1, m2 = a1 * n[2], -a0 * n[2], a0 * n[1] - a1 * n[0]
            h00 += m0 * m0 / d
            h01 += m0 * m1 / d
            h02 += m0 * m2 / d
            h11 += m1 * m1 / d
            h12 += m1 * m2 / d
            h22 += m2 * m2 / d
        return (h00, h01, h02, h01, h11, h12, h02, h12, h22)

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
        off_axis = radial > 1e-300
        safe = np.where(off_axis, radial, 1.0)
        cx = np.where(off_axis, ox / safe, 1.0)
        cy = oy / safe
        gap_r = radial - self.radius
        gap_z = np.abs(oz) - self.half
        up = np.where(oz < 0.0, -1.0, 1.0)  # sign(oz), +1 at 0 (finite points)
        out_r = np.maximum(gap_r, 0.0)
        out_z = np.maximum(gap_z, 0.0)
        out_length = np.sqrt(out_r * out_r + out_z * out_z)
        outside = out_length > 0
        inside_side = gap_r >= gap_z
        length = np.where(outside, out_length, 1.0)
        n_r = np.where(outside, out_r / length, inside_side)  # bool -> 1.0 / 0.0
        n_z = np.where(outside, out_z / length, ~inside_side) * up
        distance = np.where(outside, out_length, np.maximum(gap_r, gap_z))
        return distance, np.stack([n_r * cx, n_r * cy, n_z], axis=1)


class _BoxField(_Field):
    """Solid axis-aligned box: faces (flat), edges (distance to a line), corners (a point)."""

    def __init__(self, centre: Array, half: Array) -> None:
        self.centre, self.half = centre, half
        self._c = tuple(float(v) for v in centre)
        self._h = tuple(float(v) for v in half)

    def closest3(self, x: Vec) -> Vec:
        c, h = self._c, self._h
        return tuple(c[i] + min(max(x[i] - c[i], -h[i]), h[i]) for i in range(3))  # type: ignore[return-value]

    def hessian3(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        c, h = self._c, self._h
        clamped = [abs(x[i] - c[i]) > h[i] for i in range(3)]
        if sum(clamped) <= 1:
            return _ZERO3x3
        # (I − n̂n̂ᵀ − the free axis along an edge) / d.
        return tuple(  # type: ignore[return-value]
            ((1.0 if (i == j and clamped[i]) else 0.0) - n[i] * n[j]) / d for i in range(3) for j in range(3)
        )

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


def _solve3(H: list[float], g: list[float]) -> list[float]:
    """x with H x = g for a row-major 3 x 3 H (Gaussian elimination, partial pivoting)."""
    rows = [[H[0], H[1], H[2], g[0]], [H[3], H[4], H[5], g[1]], [H[6], H[7], H[8], g[2]]]
    for column in range(3):
        pivot = max(range(column, 3), key=lambda r: abs(rows[r][column]))
        rows[column], rows[pivot] = rows[pivot], rows[column]
        top = rows[column]
        for r in range(column + 1, 3):
            factor = rows[r][column] / top[column]
            if factor:
                row = rows[r]
                for c in range(column, 4):
                    row[c] -= factor * top[c]
    x = [0.0, 0.0, 0.0]
    for r in (2, 1, 0):
        row = rows[r]
        x[r] = (row[3] - sum(row[c] * x[c] for c in range(r + 1, 3))) / row[r]
    return x


def _rotate_hessian(w: Mat, r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
                    r20: float, r21: float, r22: float) -> list[float]:
    """Rᵀ W R, row-major, for a row-major W and R given by its entries."""
    a = (w[0] * r00 + w[1] * r10 + w[2] * r20, w[0] * r01 + w[1] * r11 + w[2] * r21,
         w[0] * r02 + w[1] * r12 + w[2] * r22,
         w[3] * r00 + w[4] * r10 + w[5] * r20, w[3] * r01 + w[4] * r11 + w[5] * r21,
         w[3] * r02 + w[4] * r12 + w[5] * r22,
         w[6] * r00 + w[7] * r10 + w[8] * r20, w[6] * r01 + w[7] * r11 + w[8] * r21,
         w[6] * r02 + w[7] * r12 + w[8] * r22)  # W R
    return [r00 * a[0] + r10 * a[3] + r20 * a[6], r00 * a[1] + r10 * a[4] + r20 * a[7],
            r00 * a[2] + r10 * a[5] + r20 * a[8],
            r01 * a[0] + r11 * a[3] + r21 * a[6], r01 * a[1] + r11 * a[4] + r21 * a[7],
            r01 * a[2] + r11 * a[5] + r21 * a[8],
            r02 * a[0] + r12 * a[3] + r22 * a[6], r02 * a[1] + r12 * a[4] + r22 * a[7],
            r02 * a[2] + r12 * a[5] + r22 * a[8]]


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

    Runs on Python floats (the field's :meth:`_Field.closest3` and
    :meth:`_Field.hessian3`): a few dozen flops per iteration, where numpy's per-call
    overhead on 3-vectors cost ~30 µs.

    Args:
        field: the object's distance field (:func:`field_for`).
        rotation, translation: the box pose; half: its half side lengths.
        start: (3,) a world point of the box near the closest one (FCL's witness).

    Returns:
        the exact pair, or None if the iteration met the object (the box touches or
        penetrates it: the caller keeps FCL's signed answer).
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
    t0, t1, t2 = translation.tolist()
    hi = half.tolist()
    lo = [-v for v in hi]
    h0, h1, h2 = hi
    s0, s1, s2 = (start - translation).tolist()
    closest, hessian = field.closest3, field.hessian3
    y = [min(max(r00 * s0 + r10 * s1 + r20 * s2, -h0), h0), min(max(r01 * s0 + r11 * s1 + r21 * s2, -h1), h1),
         min(max(r02 * s0 + r12 * s1 + r22 * s2, -h2), h2)]
    x = (t0 + r00 * y[0] + r01 * y[1] + r02 * y[2],
         t1 + r10 * y[0] + r11 * y[1] + r12 * y[2],
         t2 + r20 * y[0] + r21 * y[1] + r22 * y[2])
    p = closest(x)
    gap = (x[0] - p[0], x[1] - p[1], x[2] - p[2])
    d = math.sqrt(gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2])
    for _ in range(iterations):
        if d <= 1e-12:
            return None
        n = (gap[0] / d, gap[1] / d, gap[2] / d)
        gradient = [r00 * n[0] + r10 * n[1] + r20 * n[2],
                    r01 * n[0] + r11 * n[1] + r21 * n[2],
                    r02 * n[0] + r12 * n[1] + r22 * n[2]]
        # Coordinates held at a bound by a gradient pushing outwards are fixed.
        index = [
            i for i in range(3)
            if not ((y[i] <= lo[i] + 1e-15 and gradient[i] > 0.0) or (y[i] >= hi[i] - 1e-15 and gradient[i] < 0.0))
        ]
        count = len(index)
        if count == 0:
            break
        # H = Rᵀ H_world R (zero over a flat face or inside a curved one: nothing to rotate).
        w = hessian(x, p, d, n)
        if w is _ZERO3x3:
            H = [0.0] * 9
        else:
            H = _rotate_hessian(w, r00, r01, r02, r10, r11, r12, r20, r21, r22)
        # Flat directions (a face over a face) have zero curvature and zero gradient: the
        # small ridge only keeps the solve defined there.
        ridge = 1e-9 / max(d, 1e-9)
        step = [0.0, 0.0, 0.0]
        if count == 3:
            H[0] += ridge
            H[4] += ridge
            H[8] += ridge
            step = [-v for v in _solve3(H, gradient)]
        elif count == 1:
            i = index[0]
            step[i] = -gradient[i] / (H[4 * i] + ridge)
        else:
            i, j = index
            a_, b_, c_ = H[4 * i] + ridge, H[3 * i + j], H[4 * j] + ridge
            det = a_ * c_ - b_ * b_
            step[i] = -(c_ * gradient[i] - b_ * gradient[j]) / det
            step[j] = -(a_ * gradient[j] - b_ * gradient[i]) / det
        # Backtracking on the projected step: f is convex, so this terminates.
        scale = 1.0
        for _ in range(40):
            y0 = min(max(y[0] + scale * step[0], -h0), h0)
            y1 = min(max(y[1] + scale * step[1], -h1), h1)
            y2 = min(max(y[2] + scale * step[2], -h2), h2)
            y_new = [y0, y1, y2]
            x_new = (t0 + r00 * y0 + r01 * y1 + r02 * y2,
                     t1 + r10 * y0 + r11 * y1 + r12 * y2,
                     t2 + r20 * y0 + r21 * y1 + r22 * y2)
            p_new = closest(x_new)
            gap_new = (x_new[0] - p_new[0], x_new[1] - p_new[1], x_new[2] - p_new[2])
            d_new = math.sqrt(gap_new[0] * gap_new[0] + gap_new[1] * gap_new[1] + gap_new[2] * gap_new[2])
            if d_new <= d + 1e-15:
                break
            scale *= 0.5
        else:
            break
        moved = max(abs(y_new[0] - y[0]), abs(y_new[1] - y[1]), abs(y_new[2] - y[2]))
        y, x, p, gap, d = y_new, x_new, p_new, gap_new, d_new
        if moved <= tolerance:
            break
    if d <= 1e-12:
        return None
    return d, np.array(x), np.array(p)
