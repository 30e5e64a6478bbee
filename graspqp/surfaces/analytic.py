"""Analytic surfaces: the solids of :mod:`graspqp.geometry.solids` seen by a fingertip of radius ρ.

* :class:`Sphere` and :class:`Ellipsoid`: smooth objects (the paper's Experiment 1 uses an
  ellipsoid with point contacts).
* :class:`Box` and :class:`Cylinder`: the *offset* surfaces (rounded by the fingertip radius
  rho) of a box and a solid cylinder, i.e. exactly the surface a rounded fingertip's
  centre traces on them (paper, Fig. 2). Faces give curvature 0, edges 1/rho across them,
  corners (1/rho) I, as for :class:`~graspqp.surfaces.offset.OffsetSurface` on their meshes.

Every query is the solid's: with d, n̂ and p the solid's signed distance, outward normal
and boundary point of x, the fingertip centre's surface S_ρ = {d = ρ} gives

    point = p + ρ n̂,   contact = p,   distance = d − ρ,   K = Tᵀ H(p + ρ n̂) T,

H the solid's distance-field Hessian (its tangent part at distance ρ is S_ρ's shape
operator) and T = (t₁, t₂) the tangents of :func:`~graspqp.surfaces.base.tangent_frame`.

All shapes are given by their dimensions in metres and a ``center``; the box and the
cylinder are axis-aligned (cylinder axis = z).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import LENGTH_MAX, MAX_SAMPLES, as_count, as_number, as_positive, as_rng
from ..errors import InvalidInputError
from ..geometry.solids import BoxSolid, CylinderSolid, EllipsoidSolid, Solid, SphereSolid
from .base import Surface, SurfacePoint, tangent_frame_unchecked as tangent_frame

__all__ = ["AnalyticSurface", "Box", "Cylinder", "Ellipsoid", "Sphere"]


def _as_rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    return as_rng(rng)


def _as_count(count: int) -> int:
    """0 <= count <= MAX_SAMPLES sample points."""
    return as_count(count, "count", low=0, high=MAX_SAMPLES)


def _random_directions(rng: np.random.Generator, count: int) -> NDArray[np.float64]:
    directions = rng.normal(size=(count, 3))
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)


class AnalyticSurface(Surface):
    """The surface S_ρ = {x : d(x) = ρ} of an analytic :class:`~graspqp.geometry.solids.Solid`.

    Attributes:
        solid: the object.
        fingertip_radius: ρ.
    """

    solid: Solid

    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        rho = self.fingertip_radius
        distance, normal, contact = self.solid.nearest_points(points)
        point = contact + rho * normal
        hessian = self.solid.hessian_points(point, contact, np.full(points.shape[0], rho), normal)
        tangent1, tangent2 = tangent_frame(normal)
        rows = np.concatenate((tangent1[:, None], tangent2[:, None]), axis=1)  # (N, 2, 3) = Tᵀ
        return SurfacePoint(
            point=point,
            contact=contact,
            normal=normal,
            tangent1=tangent1,
            tangent2=tangent2,
            curvature=rows @ hessian @ np.swapaxes(rows, 1, 2),
            distance=distance - rho,
            feature=np.full(points.shape[0], -1, dtype=np.int64),
        )

    @property
    def centroid(self) -> NDArray[np.float64]:
        return self.solid.center.copy()

    @property
    def bounds(self) -> NDArray[np.float64]:
        return self.solid.bounds + np.array([[-1.0], [1.0]]) * self.fingertip_radius


class Sphere(AnalyticSurface):
    """Sphere of ``radius`` about ``center``; with a fingertip of radius rho the fingertip
    centre moves on the concentric sphere of radius ``radius + rho``.

    Curvature: K = I / (radius + rho).
    """

    def __init__(self, radius: float, center: ArrayLike = (0.0, 0.0, 0.0), fingertip_radius: float = 0.0) -> None:
        self.solid = SphereSolid(radius, center)
        self.radius, self.center = self.solid.radius, self.solid.center
        self.fingertip_radius = as_number(fingertip_radius, "fingertip_radius", low=0.0, high=LENGTH_MAX, unit="m")

    @property
    def characteristic_length(self) -> float:
        return self.radius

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


class Ellipsoid(AnalyticSurface):
    """Axis-aligned ellipsoid Σ (xᵢ − cᵢ)² / aᵢ² = 1 with semi-axes ``semi_axes`` = (a₁, a₂, a₃).

    Point contacts only (``fingertip_radius`` = 0): the offset of an ellipsoid is not an
    ellipsoid; for a rounded fingertip use ``OffsetSurface(Ellipsoid(...).to_mesh(), rho)``.
    Closest points by Newton's method (:class:`~graspqp.geometry.solids.EllipsoidSolid`).
    Curvature: with g = p / a², K = Tᵀ diag(1/a²) T / ‖g‖.
    """

    def __init__(self, semi_axes: ArrayLike, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.solid = EllipsoidSolid(semi_axes, center)
        self.semi_axes, self.center = self.solid.semi_axes, self.solid.center
        self.fingertip_radius = 0.0

    @property
    def characteristic_length(self) -> float:
        return float(self.semi_axes.max())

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


class Box(AnalyticSurface):
    """Offset surface of an axis-aligned box with full side lengths ``extents``.

    The fingertip centre stays at distance rho from the box. With p the closest box point:
    on a face (one coordinate clamped) K = 0; on an edge (two clamped) K = (1/rho) across
    the edge and 0 along it; on a corner (three clamped) K = I/rho.
    """

    def __init__(self, extents: ArrayLike, fingertip_radius: float, center: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.solid = BoxSolid(extents, center)
        self.extents, self.half_extents, self.center = self.solid.extents, self.solid.half_extents, self.solid.center
        self.fingertip_radius = _require_fingertip(fingertip_radius, "box")

    @property
    def characteristic_length(self) -> float:
        return float(np.linalg.norm(self.half_extents))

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


class Cylinder(AnalyticSurface):
    """Offset surface of a solid cylinder (axis z) of ``radius`` and ``height``.

    With the closest cylinder point p and ρ the fingertip radius:
    side: K = 1/(R + ρ) around the axis, 0 along it; caps: K = 0; rim (p on a cap's
    circle): the torus of tube radius ρ, K = (1/ρ) m mᵀ + cos φ / (R + ρ cos φ) ê_θ ê_θᵀ,
    with φ the normal's elevation, m the meridian tangent and ê_θ the circumferential one.
    """

    def __init__(
        self, radius: float, height: float, fingertip_radius: float, center: ArrayLike = (0.0, 0.0, 0.0)
    ) -> None:
        self.solid = CylinderSolid(radius, height, center)
        self.radius, self.height, self.center = self.solid.radius, self.solid.height, self.solid.center
        self.fingertip_radius = _require_fingertip(fingertip_radius, "cylinder")

    @property
    def characteristic_length(self) -> float:
        return float(np.hypot(self.radius, self.height / 2.0))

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
