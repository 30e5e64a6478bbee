"""Analytic surfaces with exact normals and curvature.

* :class:`Sphere` and :class:`Ellipsoid`: smooth objects (the paper's Experiment 1 uses an
  ellipsoid with point contacts).
* :class:`Box` and :class:`Cylinder`: the *offset* surfaces (rounded by the fingertip radius
  rho) of a box and a solid cylinder, i.e. exactly the surface a rounded fingertip's
  centre traces on them (paper, Fig. 2). Faces give curvature 0, edges 1/rho across them,
  corners (1/rho) I, as for :class:`~graspqp.surfaces.offset.OffsetSurface` on their meshes.

All shapes are given by their dimensions in metres and a ``center``; the box and the
cylinder are axis-aligned (cylinder axis = z).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_positive, as_vector
from ..errors import InvalidInputError
from .base import Surface, SurfacePoint, tangent_frame

__all__ = ["Sphere", "Ellipsoid", "Box", "Cylinder"]

# Below this distance (relative to the object size) a query point counts as lying on the
# object, where the outward direction x - p is undefined: use the face normal instead.
_ON_SURFACE = 1e-12


def _as_rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def _as_count(count: int) -> int:
    if int(count) != count or count < 0:
        raise InvalidInputError(f"count must be a non-negative integer, got {count!r}", "count")
    return int(count)


def _shape_operator_in_frame(
    shape_operator: NDArray[np.float64], tangent1: NDArray[np.float64], tangent2: NDArray[np.float64]
) -> NDArray[np.float64]:
    """(N, 2, 2) K = Tᵀ S T for (N, 3, 3) ambient shape operators S and tangents T = (t₁, t₂)."""
    rows = np.concatenate((tangent1[:, None], tangent2[:, None]), axis=1)  # (N, 2, 3)
    return rows @ shape_operator @ np.swapaxes(rows, 1, 2)


def _finish(
    contact: NDArray[np.float64],
    normal: NDArray[np.float64],
    rho: float,
    distance: NDArray[np.float64],
    shape_operator: NDArray[np.float64],
) -> SurfacePoint:
    """Assemble a SurfacePoint from object contact points, normals and ambient shape operators."""
    tangent1, tangent2 = tangent_frame(normal)
    return SurfacePoint(
        point=contact + rho * normal,
        contact=contact,
        normal=normal,
        tangent1=tangent1,
        tangent2=tangent2,
        curvature=_shape_operator_in_frame(shape_operator, tangent1, tangent2),
        distance=distance,
        feature=np.full(contact.shape[0], -1, dtype=np.int64),
    )


def _random_directions(rng: np.random.Generator, count: int) -> NDArray[np.float64]:
    directions = rng.normal(size=(count, 3))
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)


class Sphere(Surface):
    """Sphere of ``radius`` about ``center``; with a fingertip of radius rho the fingertip
    centre moves on the concentric sphere of radius ``radius + rho``.

    Curvature: K = I / (radius + rho).
    """

    def __init__(self, radius: float, center: ArrayLike = (0.0, 0.0, 0.0), fingertip_radius: float = 0.0) -> None:
        self.radius = as_positive(radius, "radius")
        self.center = as_vector(center, "center", 3)
        self.fingertip_radius = as_positive(fingertip_radius, "fingertip_radius", allow_zero=True)

    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        offset = points - self.center
        length = np.linalg.norm(offset, axis=1)
        degenerate = length < _ON_SURFACE * self.radius
        normal = np.where(degenerate[:, None], [0.0, 0.0, 1.0], offset / np.where(degenerate, 1.0, length)[:, None])
        outer = self.radius + self.fingertip_radius
        shape_operator = np.broadcast_to(np.eye(3) / outer, (points.shape[0], 3, 3))
        return _finish(self.center + self.radius * normal, normal, self.fingertip_radius, length - outer, shape_operator)

    @property
    def centroid(self) -> NDArray[np.float64]:
        return self.center.copy()

    @property
    def characteristic_length(self) -> float:
        return self.radius

    @property
    def bounds(self) -> NDArray[np.float64]:
        outer = self.radius + self.fingertip_radius
        return np.stack([self.center - outer, self.center + outer])

    def sample(self, count: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        directions = _random_directions(_as_rng(rng), _as_count(count))
        return self.center + (self.radius + self.fingertip_radius) * directions

    def to_mesh(self, subdivisions: int = 4):
        """The object as a trimesh icosphere (for plots, collision and cross-checks)."""
        import trimesh

        mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=self.radius)
        mesh.apply_translation(self.center)
        return mesh

    def describe(self) -> str:
        return f"Sphere(radius={self.radius:g}, rho={self.fingertip_radius:g})"


class Ellipsoid(Surface):
    """Axis-aligned ellipsoid Σ (xᵢ − cᵢ)² / aᵢ² = 1 with semi-axes ``semi_axes`` = (a₁, a₂, a₃).

    Point contacts only (``fingertip_radius`` = 0): the offset of an ellipsoid is not an
    ellipsoid; for a rounded fingertip use ``OffsetSurface(Ellipsoid(...).to_mesh(), rho)``.

    The closest point is x = a² ∘ y / (a² + t) with t the root of
    Σ (aᵢ yᵢ / (aᵢ² + t))² = 1, found by Newton's method started left of the root
    (where the function is convex and decreasing, so the iterates increase monotonically).
    Curvature: with g = x / a², K = Tᵀ diag(1/a²) T / ‖g‖.
    """

    _NEWTON_ITERATIONS = 60

    def __init__(self, semi_axes: ArrayLike, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        axes = as_vector(semi_axes, "semi_axes", 3)
        if np.any(axes <= 0):
            raise InvalidInputError(f"semi_axes must all be > 0, got {axes.tolist()}", "semi_axes")
        self.semi_axes = axes
        self.center = as_vector(center, "center", 3)
        self.fingertip_radius = 0.0

    def _closest(self, offset: NDArray[np.float64]) -> NDArray[np.float64]:
        """Closest points (relative to the centre) for (N, 3) offsets from the centre."""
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
            d0, d1, d2 = s0 + t, s1 + t, s2 + t
            r0, r1, r2 = a0 * y0 / d0, a1 * y1 / d1, a2_ * y2 / d2
            q0, q1, q2 = r0 * r0, r1 * r1, r2 * r2
            value = q0 + q1 + q2 - 1.0
            slope = -2.0 * (q0 / d0 + q1 / d1 + q2 / d2)
            step = value / slope
            t = t - step
            if iteration == 0:
                t = np.maximum(t, lower)
            elif np.all(np.abs(step) <= 1e-14 * (1.0 + np.abs(t))):
                break
        closest = a2 * y / (a2 + t[:, None])
        return np.where(offset >= 0, 1.0, -1.0) * closest * scale

    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        offset = points - self.center
        closest = self._closest(offset)
        inverse_square = 1.0 / (self.semi_axes * self.semi_axes)
        gradient = closest * inverse_square
        gradient_norm = np.linalg.norm(gradient, axis=1)
        normal = gradient / gradient_norm[:, None]
        inside = np.sum(offset * offset * inverse_square, axis=1) < 1.0
        distance = np.linalg.norm(offset - closest, axis=1)
        distance = np.where(inside, -distance, distance)
        shape_operator = np.zeros((points.shape[0], 3, 3))
        shape_operator[:, [0, 1, 2], [0, 1, 2]] = inverse_square / gradient_norm[:, None]
        return _finish(self.center + closest, normal, 0.0, distance, shape_operator)

    @property
    def centroid(self) -> NDArray[np.float64]:
        return self.center.copy()

    @property
    def characteristic_length(self) -> float:
        return float(self.semi_axes.max())

    @property
    def bounds(self) -> NDArray[np.float64]:
        return np.stack([self.center - self.semi_axes, self.center + self.semi_axes])

    def sample(self, count: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        """Points uniform in *area* on the ellipsoid (rejection from the mapped sphere).

        For x = a ∘ u with u on the unit sphere, dA/dΩ = a₁a₂a₃ ‖u / a‖, so u is kept with
        probability ‖u / a‖ · min(a).
        """
        generator = _as_rng(rng)
        count = _as_count(count)
        kept: list[NDArray[np.float64]] = []
        total = 0
        while total < count:
            directions = _random_directions(generator, max(2 * (count - total), 16))
            weight = np.linalg.norm(directions / self.semi_axes, axis=1) * self.semi_axes.min()
            accepted = directions[generator.random(directions.shape[0]) < weight]
            kept.append(accepted)
            total += accepted.shape[0]
        return self.center + np.concatenate(kept)[:count] * self.semi_axes

    def to_mesh(self, subdivisions: int = 4):
        """The ellipsoid as a scaled trimesh icosphere."""
        import trimesh

        mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
        mesh.apply_scale(self.semi_axes)
        mesh.apply_translation(self.center)
        return mesh

    def describe(self) -> str:
        axes = ", ".join(f"{value:g}" for value in self.semi_axes)
        return f"Ellipsoid(semi_axes=({axes}))"


def _require_fingertip(fingertip_radius: float, shape: str) -> float:
    try:
        return as_positive(fingertip_radius, "fingertip_radius")
    except InvalidInputError:
        raise InvalidInputError(
            f"a {shape} has sharp edges, so its fingertip-centre surface needs a rounded "
            f"fingertip: give fingertip_radius > 0 (metres), got {fingertip_radius!r}",
            "fingertip_radius",
        ) from None


class Box(Surface):
    """Offset surface of an axis-aligned box with full side lengths ``extents``.

    The fingertip centre stays at distance rho from the box. With p the closest box point:
    on a face (one coordinate clamped) K = 0; on an edge (two clamped) K = (1/rho) across
    the edge and 0 along it; on a corner (three clamped) K = I/rho. In ambient form
    S = (1/rho)(I − Σ e_a e_aᵀ) over the unclamped axes a, and K = Tᵀ S T.
    """

    def __init__(self, extents: ArrayLike, fingertip_radius: float, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        sides = as_vector(extents, "extents", 3)
        if np.any(sides <= 0):
            raise InvalidInputError(f"extents must all be > 0, got {sides.tolist()}", "extents")
        self.extents = sides
        self.half_extents = sides / 2.0
        self.fingertip_radius = _require_fingertip(fingertip_radius, "box")
        self.center = as_vector(center, "center", 3)

    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        half = self.half_extents
        rho = self.fingertip_radius
        offset = points - self.center
        clamped = np.clip(offset, -half, half)
        gap = offset - clamped
        gap_length = np.linalg.norm(gap, axis=1)
        outside = gap_length > _ON_SURFACE * half.max()
        # Inside (or on) the box: the closest boundary point is on the nearest face.
        depth = half - np.abs(offset)
        nearest_axis = np.argmin(depth, axis=1)
        rows = np.arange(points.shape[0])
        face_sign = np.where(offset[rows, nearest_axis] >= 0, 1.0, -1.0)
        inside_normal = np.zeros_like(offset)
        inside_normal[rows, nearest_axis] = face_sign
        inside_contact = offset.copy()
        inside_contact[rows, nearest_axis] = face_sign * half[nearest_axis]
        normal = np.where(outside[:, None], gap / np.where(outside, gap_length, 1.0)[:, None], inside_normal)
        contact = np.where(outside[:, None], clamped, inside_contact)
        distance = np.where(outside, gap_length, -depth[rows, nearest_axis]) - rho
        # Axes along which p is clamped to the box boundary: the rounded directions.
        on_boundary = np.abs(gap) > _ON_SURFACE * half.max()
        on_boundary[~outside] = False
        on_boundary[rows[~outside], nearest_axis[~outside]] = True
        # S = (1/rho)(I - sum over free axes e eᵀ) = (1/rho) diag(clamped axes). On a face
        # only the normal's axis is clamped, and projecting onto the tangents gives K = 0.
        shape_operator = np.zeros((points.shape[0], 3, 3))
        shape_operator[:, [0, 1, 2], [0, 1, 2]] = on_boundary / rho
        return _finish(self.center + contact, normal, rho, distance, shape_operator)

    @property
    def centroid(self) -> NDArray[np.float64]:
        return self.center.copy()

    @property
    def characteristic_length(self) -> float:
        return float(np.linalg.norm(self.half_extents))

    @property
    def bounds(self) -> NDArray[np.float64]:
        reach = self.half_extents + self.fingertip_radius
        return np.stack([self.center - reach, self.center + reach])

    def sample(self, count: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        """Points on the offset surface above the box faces, uniform by face area."""
        generator = _as_rng(rng)
        count = _as_count(count)
        half = self.half_extents
        areas = np.array([half[1] * half[2], half[0] * half[2], half[0] * half[1]])
        axis = generator.choice(3, size=count, p=areas / areas.sum())
        sign = generator.choice([-1.0, 1.0], size=count)
        local = generator.uniform(-half, half, size=(count, 3))
        rows = np.arange(count)
        local[rows, axis] = sign * (half[axis] + self.fingertip_radius)
        return self.center + local

    def to_mesh(self):
        """The box itself as a trimesh (12 triangles)."""
        import trimesh

        mesh = trimesh.creation.box(extents=self.extents)
        mesh.apply_translation(self.center)
        return mesh

    def describe(self) -> str:
        sides = ", ".join(f"{value:g}" for value in self.extents)
        return f"Box(extents=({sides}), rho={self.fingertip_radius:g})"


class Cylinder(Surface):
    """Offset surface of a solid cylinder (axis z) of ``radius`` and ``height``.

    With the closest cylinder point p and ρ the fingertip radius:
    side: K = 1/(R + ρ) around the axis, 0 along it; caps: K = 0; rim (p on a cap's
    circle): the torus of tube radius ρ, K = (1/ρ) m mᵀ + cos φ / (R + ρ cos φ) ê_θ ê_θᵀ,
    with φ the normal's elevation, m the meridian tangent and ê_θ the circumferential one.
    """

    def __init__(
        self, radius: float, height: float, fingertip_radius: float, center: ArrayLike = (0.0, 0.0, 0.0)
    ) -> None:
        self.radius = as_positive(radius, "radius")
        self.height = as_positive(height, "height")
        self.fingertip_radius = _require_fingertip(fingertip_radius, "cylinder")
        self.center = as_vector(center, "center", 3)

    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        radius, half_height, rho = self.radius, self.height / 2.0, self.fingertip_radius
        tiny = _ON_SURFACE * max(radius, half_height)
        offset = points - self.center
        radial_length = np.hypot(offset[:, 0], offset[:, 1])
        axial = offset[:, 2]
        radial_dir = np.zeros_like(offset)
        radial_dir[:, 0] = 1.0
        away = radial_length >= tiny
        radial_dir[away, :2] = offset[away, :2] / radial_length[away, None]
        # In the (r, z) half-plane the solid is the rectangle [0, R] x [-h, h].
        gap_r = radial_length - radius
        gap_z = np.abs(axial) - half_height
        out_r, out_z = np.maximum(gap_r, 0.0), np.maximum(gap_z, 0.0)
        out_length = np.hypot(out_r, out_z)
        outside = out_length > tiny
        to_side = gap_r >= gap_z  # inside: nearer the side than a cap
        safe = np.where(outside, out_length, 1.0)
        normal_r = np.where(outside, out_r / safe, to_side)
        normal_z = np.where(outside, out_z / safe, ~to_side) * np.where(axial >= 0, 1.0, -1.0)
        solid_distance = np.where(outside, out_length, np.maximum(gap_r, gap_z))
        normal = normal_r[:, None] * radial_dir
        normal[:, 2] = normal_z
        contact = offset - solid_distance[:, None] * normal  # the closest point of the solid
        # Curvatures: cos φ / (R + ρ cos φ) around the axis covers side (φ = 0), caps
        # (φ = ±π/2) and rim; the rim (a torus of tube radius ρ) adds 1/ρ in the meridian.
        around = np.stack([-radial_dir[:, 1], radial_dir[:, 0], np.zeros_like(axial)], axis=1)  # ê_θ
        meridian = -normal_z[:, None] * radial_dir
        meridian[:, 2] = normal_r
        on_rim = outside & (gap_r > tiny) & (gap_z > tiny)
        shape_operator = (on_rim / rho)[:, None, None] * (meridian[:, :, None] * meridian[:, None, :])
        circumferential = normal_r / (radius + rho * normal_r)
        shape_operator += circumferential[:, None, None] * (around[:, :, None] * around[:, None, :])
        distance = solid_distance - rho
        return _finish(self.center + contact, normal, rho, distance, shape_operator)

    @property
    def centroid(self) -> NDArray[np.float64]:
        return self.center.copy()

    @property
    def characteristic_length(self) -> float:
        return float(np.hypot(self.radius, self.height / 2.0))

    @property
    def bounds(self) -> NDArray[np.float64]:
        reach = np.array([self.radius, self.radius, self.height / 2.0]) + self.fingertip_radius
        return np.stack([self.center - reach, self.center + reach])

    def sample(self, count: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        """Points on the offset surface above the side and the caps, uniform by area."""
        generator = _as_rng(rng)
        count = _as_count(count)
        radius, half_height, rho = self.radius, self.height / 2.0, self.fingertip_radius
        side_area = 2.0 * np.pi * radius * self.height
        cap_area = np.pi * radius * radius
        on_side = generator.random(count) < side_area / (side_area + 2.0 * cap_area)
        angle = generator.uniform(0.0, 2.0 * np.pi, count)
        # Caps: radius sqrt-distributed for uniform area.
        radial = np.where(on_side, radius + rho, radius * np.sqrt(generator.random(count)))
        axial = np.where(
            on_side,
            generator.uniform(-half_height, half_height, count),
            generator.choice([-1.0, 1.0], size=count) * (half_height + rho),
        )
        return self.center + np.stack([radial * np.cos(angle), radial * np.sin(angle), axial], axis=1)

    def to_mesh(self, sections: int = 64):
        """The cylinder as a trimesh with ``sections`` sides."""
        import trimesh

        mesh = trimesh.creation.cylinder(radius=self.radius, height=self.height, sections=sections)
        mesh.apply_translation(self.center)
        return mesh

    def describe(self) -> str:
        return f"Cylinder(radius={self.radius:g}, height={self.height:g}, rho={self.fingertip_radius:g})"
