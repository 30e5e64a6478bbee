"""Analytic solids: closest point, signed distance, outward normal and distance-field Hessian.

Each solid is written once here and used by both the analytic surfaces
(:mod:`graspqp.surfaces.analytic`: the fingertip-centre surface at distance ρ and its
curvature) and the collision limits (:mod:`graspqp.limits.proximity`: body-to-object
distances and the Newton polish of :mod:`graspqp.geometry.polish`).

For a solid O and a point x, with p the closest point of O's boundary:

* signed distance d(x) = ±‖x − p‖, positive outside O, negative inside;
* outward normal n̂ = ∇d(x) (the direction in which d increases), so x = p + d n̂;
* Hessian H(x) = ∇²d(x) = ∂n̂/∂x, symmetric with H n̂ = 0 (defined off the medial set,
  where two boundary points tie, and off the seams where the boundary's curvature jumps:
  there either side's value is returned). At a point at distance d from a
  boundary point with shape operator S (in the tangent plane), H = S (I + d S)⁻¹: its
  tangent-plane restriction is the shape operator of the level set {d = d(x)}, which is
  what an offset surface's curvature is.

Two forms of every query: on floats for one point (:meth:`Solid.nearest`,
:meth:`Solid.closest_point`, :meth:`Solid.hessian_at`; the Newton polish and the collision
broad phase call these for one point at a time, where numpy's per-call overhead of ~1 µs
per operation on 3-vectors would cost several times the arithmetic) and on (N, 3) arrays
(:meth:`Solid.nearest_points`, :meth:`Solid.hessian_points`). A solid implements one form
of each and inherits the other: the sphere, box and cylinder have closed forms on floats
(the array form loops over them), the ellipsoid's Newton iteration is vectorized (the float
form wraps it).

All solids are axis-aligned, given by their dimensions in metres and a ``center``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import LENGTH_MAX, LENGTH_MIN, as_length, as_position, as_vector
from ..errors import InvalidInputError

__all__ = [
    "BoxSolid",
    "CylinderSolid",
    "EllipsoidSolid",
    "Mat",
    "SPEC_KINDS",
    "Solid",
    "SphereSolid",
    "Vec",
    "ZERO_MATRIX",
    "ellipsoid_newton_step",
]

Array = NDArray[np.float64]
Vec = tuple[float, float, float]
#: A row-major 3 x 3 matrix on floats.
Mat = tuple[float, float, float, float, float, float, float, float, float]
#: The zero Hessian (flat faces, interiors); returned as this very object, so callers may
#: test ``H is ZERO_MATRIX`` to skip work.
ZERO_MATRIX: Mat = (0.0,) * 9

#: Analytic spec kinds (``"kind:numbers"``) and what their numbers mean (all in metres).
SPEC_KINDS = {
    "sphere": ("R", "radius"),
    "ellipsoid": ("a,b,c", "semi-axes"),
    "box": ("x,y,z", "full side lengths"),
    "cylinder": ("R,H", "radius and height, axis z"),
}

# Below this distance (relative to the solid's size) a point counts as lying on the
# boundary, where the outward direction x − p is undefined: a face normal is used instead.
ON_SURFACE = 1e-12


def _positive_triple(value: ArrayLike, name: str) -> Array:
    """Three lengths within [10⁻⁶, 10³] m, or InvalidInputError naming ``name``."""
    triple = as_vector(value, name, 3)
    if np.any(triple < LENGTH_MIN) or np.any(triple > LENGTH_MAX):
        raise InvalidInputError(
            f"{name} must all be within [{LENGTH_MIN:g}, {LENGTH_MAX:g}] m, got {triple.tolist()}", name
        )
    return triple


class Solid:
    """An analytic solid: subclasses implement the float pair (:meth:`nearest`,
    :meth:`hessian_at`) or the array pair (:meth:`nearest_points`, :meth:`hessian_points`).

    Attributes:
        center: (3,) centre in metres.
    """

    center: Array

    def nearest(self, x: Vec) -> tuple[float, Vec, Vec]:
        """(d, n̂, p) of one point on floats: signed distance, outward normal, boundary point."""
        distance, normal, closest = self.nearest_points(np.array([x], dtype=np.float64))
        return float(distance[0]), tuple(normal[0].tolist()), tuple(closest[0].tolist())  # type: ignore[return-value]

    def closest_point(self, x: Vec) -> Vec:
        """The point of the solid closest to a point x outside it, on floats."""
        return self.nearest(x)[2]

    def hessian_at(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        """H(x), row-major, given x's boundary point p, signed distance d and normal n̂."""
        H = self.hessian_points(np.array([x]), np.array([p]), np.array([d]), np.array([n]))
        return tuple(H[0].ravel().tolist())  # type: ignore[return-value]

    def nearest_points(self, points: Array) -> tuple[Array, Array, Array]:
        """(N,) signed distances, (N, 3) outward normals and (N, 3) boundary points."""
        table = np.array([(d, *n, *p) for d, n, p in map(self.nearest, points.tolist())]).reshape(-1, 7)
        return table[:, 0], table[:, 1:4], table[:, 4:7]

    def hessian_points(self, points: Array, closest: Array, distance: Array, normal: Array) -> Array:
        """(N, 3, 3) Hessians H at ``points`` (with their boundary points, distances, normals)."""
        rows = [
            self.hessian_at(tuple(x), tuple(p), d, tuple(n))  # type: ignore[arg-type]
            for x, p, d, n in zip(points.tolist(), closest.tolist(), distance.tolist(), normal.tolist())
        ]
        return np.array(rows, dtype=np.float64).reshape(-1, 3, 3)

    def signed_distance(self, points: ArrayLike) -> Array:
        """(N,) signed distances of (N, 3) points: > 0 outside, < 0 inside."""
        return self.nearest_points(np.asarray(points, dtype=np.float64).reshape(-1, 3))[0]

    def hessian(self, points: ArrayLike) -> Array:
        """(N, 3, 3) distance-field Hessians at (N, 3) points (:meth:`hessian_points`)."""
        array = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        distance, normal, closest = self.nearest_points(array)
        return self.hessian_points(array, closest, distance, normal)

    @property
    def half_extents(self) -> Array:
        """(3,) half side lengths of the solid's axis-aligned bounding box."""
        raise NotImplementedError

    @property
    def bounds(self) -> Array:
        """(2, 3) axis-aligned bounds: min row, max row."""
        return np.stack([self.center - self.half_extents, self.center + self.half_extents])


class SphereSolid(Solid):
    """Ball of ``radius`` about ``center``: d = ‖x − c‖ − R, n̂ = (x − c)/‖x − c‖,
    H = (I − n̂n̂ᵀ)/(d + R) (at the centre itself n̂ = ẑ)."""

    def __init__(self, radius: float, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.radius = as_length(radius, "radius")
        self.center = as_position(center, "center")
        self._c = tuple(self.center.tolist())

    def nearest(self, x: Vec) -> tuple[float, Vec, Vec]:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        length = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
        if length < ON_SURFACE * self.radius:
            n: Vec = (0.0, 0.0, 1.0)
        else:
            n = (o0 / length, o1 / length, o2 / length)
        r = self.radius
        return length - r, n, (c0 + r * n[0], c1 + r * n[1], c2 + r * n[2])

    def hessian_at(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        k = 1.0 / (d + self.radius)
        n0, n1, n2 = n
        return ((1.0 - n0 * n0) * k, -n0 * n1 * k, -n0 * n2 * k,
                -n1 * n0 * k, (1.0 - n1 * n1) * k, -n1 * n2 * k,
                -n2 * n0 * k, -n2 * n1 * k, (1.0 - n2 * n2) * k)  # fmt: skip

    @property
    def half_extents(self) -> Array:
        return np.full(3, self.radius)


class BoxSolid(Solid):
    """Solid axis-aligned box with full side lengths ``extents``.

    Outside: p = c + clip(x − c, −e/2, e/2), d = ‖x − p‖. Inside: p on the nearest face,
    d = −(depth of that face). H is 0 over a face (one coordinate clamped),
    (I − n̂n̂ᵀ − e_f e_fᵀ)/d over an edge (e_f the free axis: distance to a line), and
    (I − n̂n̂ᵀ)/d over a corner (distance to a point).
    """

    def __init__(self, extents: ArrayLike, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        sides = _positive_triple(extents, "extents")
        self.extents = sides
        self.center = as_position(center, "center")
        self._half = sides / 2.0
        self._c = tuple(self.center.tolist())
        self._h = tuple(self._half.tolist())
        self._tiny = ON_SURFACE * max(self._h)

    @property
    def half_extents(self) -> Array:
        return self._half

    def _clamped(self, x: Vec) -> tuple[list[float], list[float]]:
        """(x − c, the box point closest to x relative to c): clip(x − c, −e/2, e/2)."""
        c, h = self._c, self._h
        offset = [x[0] - c[0], x[1] - c[1], x[2] - c[2]]
        return offset, [min(max(offset[i], -h[i]), h[i]) for i in range(3)]

    def closest_point(self, x: Vec) -> Vec:
        c, (_, q) = self._c, self._clamped(x)
        return (c[0] + q[0], c[1] + q[1], c[2] + q[2])

    def nearest(self, x: Vec) -> tuple[float, Vec, Vec]:
        c, h = self._c, self._h
        offset, q = self._clamped(x)
        g0, g1, g2 = offset[0] - q[0], offset[1] - q[1], offset[2] - q[2]
        length = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if length > self._tiny:
            return length, (g0 / length, g1 / length, g2 / length), (c[0] + q[0], c[1] + q[1], c[2] + q[2])
        # Inside (or on) the box: the closest boundary point is on the nearest face.
        depth = [h[i] - abs(offset[i]) for i in range(3)]
        axis = min(range(3), key=depth.__getitem__)  # the first of equal depths, as np.argmin
        sign = 1.0 if offset[axis] >= 0 else -1.0
        normal = [0.0, 0.0, 0.0]
        normal[axis] = sign
        offset[axis] = sign * h[axis]
        return -depth[axis], tuple(normal), tuple(c[i] + offset[i] for i in range(3))  # type: ignore[return-value]

    def hessian_at(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        c, h = self._c, self._h
        clamped = [abs(x[i] - c[i]) > h[i] for i in range(3)]
        if sum(clamped) <= 1:
            return ZERO_MATRIX
        # (I − n̂n̂ᵀ − the free axis along an edge) / d.
        return tuple(  # type: ignore[return-value]
            ((1.0 if (i == j and clamped[i]) else 0.0) - n[i] * n[j]) / d for i in range(3) for j in range(3)
        )


class CylinderSolid(Solid):
    """Solid cylinder of ``radius`` R and ``height`` 2h about the z axis through ``center``.

    In the (r, z) half-plane the solid is the rectangle [0, R] x [−h, h]: outside it, p is
    the clamped point (side, cap, or rim circle); inside, the nearer of the side and the
    caps. H: over the side and the rim, curvature around the axis n̂_r/r ê_θ ê_θᵀ (r the
    radial distance of x, ê_θ the circumferential direction); over the rim also m mᵀ/d
    (m = ê_θ × n̂, distance to a circle curves in the meridian plane); over a cap, 0.
    """

    def __init__(self, radius: float, height: float, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.radius = as_length(radius, "radius")
        self.height = as_length(height, "height")
        self.center = as_position(center, "center")
        self.half_height = self.height / 2.0
        self._c = tuple(self.center.tolist())
        self._tiny = ON_SURFACE * max(self.radius, self.half_height)

    @property
    def half_extents(self) -> Array:
        return np.array([self.radius, self.radius, self.half_height])

    def closest_point(self, x: Vec) -> Vec:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        radial = math.hypot(o0, o1)
        scale = 1.0 if radial <= self.radius else self.radius / radial
        axial = min(max(o2, -self.half_height), self.half_height)
        return (c0 + o0 * scale, c1 + o1 * scale, c2 + axial)

    def nearest(self, x: Vec) -> tuple[float, Vec, Vec]:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        radial = math.hypot(o0, o1)
        cx, cy = (o0 / radial, o1 / radial) if radial >= self._tiny else (1.0, 0.0)
        gap_r, gap_z = radial - self.radius, abs(o2) - self.half_height
        up = 1.0 if o2 >= 0 else -1.0
        out_r, out_z = max(gap_r, 0.0), max(gap_z, 0.0)
        length = math.hypot(out_r, out_z)
        if length > self._tiny:
            n_r, n_z = out_r / length, out_z / length * up
            return length, (n_r * cx, n_r * cy, n_z), self.closest_point(x)
        if gap_r >= gap_z:  # inside, nearer the side than a cap
            d, n = max(gap_r, gap_z), (cx, cy, 0.0)
        else:
            d, n = max(gap_r, gap_z), (0.0, 0.0, up)
        return d, n, (x[0] - d * n[0], x[1] - d * n[1], x[2] - d * n[2])

    def hessian_at(self, x: Vec, p: Vec, d: float, n: Vec) -> Mat:
        c0, c1, c2 = self._c
        o0, o1, o2 = x[0] - c0, x[1] - c1, x[2] - c2
        radial = math.hypot(o0, o1)
        if radial <= 1e-300 or (radial <= self.radius and (d >= 0.0 or n[2] != 0.0)):
            return ZERO_MATRIX  # over a cap, or inside nearer a cap: flat
        # Distance to the side line or the rim circle: curvature around the axis (ê_θ).
        a0, a1 = -o1 / radial, o0 / radial
        k = (n[0] * o0 + n[1] * o1) / radial / radial
        h00, h01, h11 = k * a0 * a0, k * a0 * a1, k * a1 * a1
        h02 = h12 = h22 = 0.0
        if abs(o2) > self.half_height:
            # Rim: distance to a circle also curves in the meridian plane: m = ê_θ × n̂.
            m0, m1, m2 = a1 * n[2], -a0 * n[2], a0 * n[1] - a1 * n[0]
            h00 += m0 * m0 / d
            h01 += m0 * m1 / d
            h02 += m0 * m2 / d
            h11 += m1 * m1 / d
            h12 += m1 * m2 / d
            h22 += m2 * m2 / d
        return (h00, h01, h02, h01, h11, h12, h02, h12, h22)


def ellipsoid_newton_step(t: Any, a0: float, a1: float, a2: float, s0: float, s1: float, s2: float,
                          y0: Any, y1: Any, y2: Any) -> Any:
    """The Newton step g(t) / g'(t) for g(t) = Σ (aᵢ yᵢ / (sᵢ + t))² − 1, sᵢ = aᵢ², on floats or arrays alike.

    g'(t) = −2 Σ qᵢ / (sᵢ + t) with qᵢ = (aᵢ yᵢ / (sᵢ + t))². Shared, operation for operation, by
    :meth:`EllipsoidSolid.closest_offsets` and the compiled free-contact kernels.
    """
    d0, d1, d2 = s0 + t, s1 + t, s2 + t
    r0, r1, r2 = a0 * y0 / d0, a1 * y1 / d1, a2 * y2 / d2
    q0, q1, q2 = r0 * r0, r1 * r1, r2 * r2
    value = q0 + q1 + q2 - 1.0
    slope = -2.0 * (q0 / d0 + q1 / d1 + q2 / d2)
    return value / slope


class EllipsoidSolid(Solid):
    """Solid axis-aligned ellipsoid Σ (xᵢ − cᵢ)² / aᵢ² ≤ 1, semi-axes ``semi_axes`` = (a₁, a₂, a₃).

    The closest point is p = a² ∘ y / (a² + t) (y = x − c) with t the root of
    Σ (aᵢ yᵢ / (aᵢ² + t))² = 1, found by Newton's method started left of the root (where
    the function is convex and decreasing, so the iterates increase monotonically).
    With g = p / a² (the gradient direction), the boundary's shape operator is
    S = P diag(1/a²) P / ‖g‖ (P = I − n̂n̂ᵀ), and H = S (I + d S)⁻¹.
    """

    _NEWTON_ITERATIONS = 60

    def __init__(self, semi_axes: ArrayLike, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.semi_axes = _positive_triple(semi_axes, "semi_axes")
        self.center = as_position(center, "center")

    @property
    def half_extents(self) -> Array:
        return self.semi_axes

    def closest_offsets(self, offset: Array) -> Array:
        """Closest boundary points, relative to the centre, for (N, 3) offsets from the centre."""
        axes = self.semi_axes
        scale = axes.max()
        # Work in units of the largest semi-axis so tolerances are scale free.
        a = axes / scale
        y = np.abs(offset) / scale
        # A zero coordinate along an axis makes the root bracket degenerate for interior
        # points; nudging it breaks the tie between two mirror-image closest points.
        y = np.maximum(y, 1e-12)
        a2 = a * a
        # One Newton step from t = 0 lands left of the root (the function is convex), as
        # does the bound max(a y - a²); from there the iterates rise monotonically.
        lower = np.max(a * y - a2, axis=1)
        t = np.zeros(y.shape[0])
        # Column-wise arithmetic: reductions over an axis of length 3 cost more than this.
        (a0, a1, a2_), (s0, s1, s2) = (a[0], a[1], a[2]), (a2[0], a2[1], a2[2])
        y0, y1, y2 = y[:, 0], y[:, 1], y[:, 2]
        for iteration in range(self._NEWTON_ITERATIONS):
            step = ellipsoid_newton_step(t, a0, a1, a2_, s0, s1, s2, y0, y1, y2)
            t = t - step
            if iteration == 0:
                t = np.maximum(t, lower)
            elif np.all(np.abs(step) <= 1e-14 * (1.0 + np.abs(t))):
                break
        closest = a2 * y / (a2 + t[:, None])
        return np.where(offset >= 0, 1.0, -1.0) * closest * scale

    def nearest_points(self, points: Array) -> tuple[Array, Array, Array]:
        offset = points - self.center
        closest = self.closest_offsets(offset)
        inverse_square = 1.0 / (self.semi_axes * self.semi_axes)
        gradient = closest * inverse_square
        normal = gradient / np.linalg.norm(gradient, axis=1)[:, None]
        inside = np.sum(offset * offset * inverse_square, axis=1) < 1.0
        distance = np.linalg.norm(offset - closest, axis=1)
        return np.where(inside, -distance, distance), normal, self.center + closest

    def hessian_points(self, points: Array, closest: Array, distance: Array, normal: Array) -> Array:
        inverse_square = 1.0 / (self.semi_axes * self.semi_axes)
        gradient_norm = np.linalg.norm((closest - self.center) * inverse_square, axis=1)
        # P D P = D − n (Dn)ᵀ − (Dn) nᵀ + (nᵀDn) n nᵀ for D = diag(1/a²): whole-array products,
        # cheaper than batched 3 x 3 matrix products (Experiment 1 queries 200 points a step).
        scaled = normal * inverse_square
        cross_terms = normal[:, :, None] * scaled[:, None, :]
        shape = np.sum(scaled * normal, axis=1)[:, None, None] * (normal[:, :, None] * normal[:, None, :])
        shape -= cross_terms
        shape -= np.swapaxes(cross_terms, 1, 2)
        shape[:, [0, 1, 2], [0, 1, 2]] += inverse_square
        shape /= gradient_norm[:, None, None]
        if not np.any(distance):
            return shape
        # S (I + d S)⁻¹: S and (I + d S)⁻¹ commute, so the product is symmetric.
        return np.linalg.solve(np.eye(3) + distance[:, None, None] * shape, shape)
