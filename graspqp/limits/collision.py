"""Collision limits: velocity dampers that keep hand bodies clear of the object and the table.

For every pair j of a hand body and an obstacle closer than ``detection_distance``, with
d_j the signed distance (negative when penetrating), the row

    −∇d_j · Δq ≤ ξ (d_j − d_safe)                 label ``"collision:<body>/<obstacle>"``

lets the pair approach by at most the fraction ξ of its remaining margin per step, so
d_j tends to d_safe and (to first order) never below it. The gradient is
∇_q d_j = n̂ᵀ J_w(q): n̂ the unit direction from the obstacle's witness point to the
body's witness point w (the direction of increasing separation; for penetrating pairs
the witness points swap sides and n̂ = (w − o)/d keeps that meaning), J_w the Jacobian of
the body point w (:meth:`graspqp.hands.Hand.point_jacobian`). This is exact for convex
pairs with unique witness points (envelope theorem).

Obstacles:

* :class:`ObjectObstacle`: the grasped object. Analytic shapes become FCL primitives
  (exact signed distance by GJK/EPA). A mesh is split into convex pieces, the convex hulls
  of ``pieces`` slabs along its longest axis; their union contains the object, so the
  distance used by the limit is a lower bound of the true one (conservative: concavities
  within a slab are filled). FCL on the raw mesh costs 0.5–7 ms per body on 16k-face
  scans, the slab hulls ~15 µs each. :meth:`ObjectObstacle.distance` gives the exact
  signed distance to the mesh itself, for verification.
  By default it watches palms and links, not the fingertip spheres, which touch the
  object by design. Besides the closest pair, each box corner within the detection
  distance gets its own row (point-to-object distance: exact on primitives, the largest
  face-plane value of the hull piece on meshes, a lower bound), so a face lying along the
  object cannot be tilted into it about the current witness point.
* :class:`TablePlane`: the half-space z ≥ height. It watches every body, fingertips
  included: one row per box corner (and per sphere bottom) within the detection distance,
  d = z − height, n̂ = ẑ.

The limit is soft (``softenable``): when a pair is already closer than d_safe (h < 0) and
the step limits keep the hand from clearing it in one step, the step QP relaxes that row
by the least amount possible (:mod:`graspqp.step`) and reports it, instead of failing.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_positive
from ..errors import InvalidInputError, MeshError
from ..hands.base import BODY_KINDS, Body
from ._distance import field_for, polish_box_distance
from .base import Constraint, Limit

__all__ = [
    "Proximity",
    "Obstacle",
    "TablePlane",
    "ObjectObstacle",
    "CollisionLimit",
    "DEFAULT_SAFETY_DISTANCE",
]

Array = NDArray[np.float64]

#: d_safe per body kind (metres): the palm keeps 5 mm, links 2 mm, fingertips 1 mm (from
#: the table: the object itself is not watched for fingertips, which touch it by design).
DEFAULT_SAFETY_DISTANCE: dict[str, float] = {"palm": 0.005, "link": 0.002, "fingertip": 0.001}

# Witness points closer than this (m) give no usable direction; another source is used.
_DEGENERATE = 1e-9


@dataclass(frozen=True)
class Proximity:
    """One (body, obstacle) distance with what the limit needs to linearize it.

    Attributes:
        distance: signed distance d (m), negative when penetrating.
        point: (3,) witness point on the body (a point that moves with the body).
        normal: (3,) unit ∂d/∂w: the direction in which moving w increases d.
        label: ``"<body>/<obstacle>"`` plus ``":<detail>"`` when a pair gives several rows.
    """

    distance: float
    point: Array
    normal: Array
    label: str


class Obstacle(ABC):
    """Something hand bodies must stay clear of.

    Attributes:
        name: used in row labels.
        watches: the body kinds (:data:`graspqp.hands.BODY_KINDS`) this obstacle checks.
    """

    name: str
    watches: tuple[str, ...]

    @abstractmethod
    def proximities(self, body: Body, within: float) -> list[Proximity]:
        """The rows' data for ``body``: every distance below ``within`` (m), possibly none."""

    def proximities_of(self, bodies: Sequence[Body], within: float) -> list[list[Proximity]]:
        """:meth:`proximities` of several bodies at once, in order (obstacles may batch)."""
        return [self.proximities(body, within) for body in bodies]

    @abstractmethod
    def distance(self, body: Body) -> float:
        """The exact signed distance (m) between ``body`` and this obstacle."""


def _check_watches(watches: Sequence[str]) -> tuple[str, ...]:
    watched = tuple(watches)
    unknown = [kind for kind in watched if kind not in BODY_KINDS]
    if unknown or not watched:
        raise InvalidInputError(
            f"watches must name body kinds among {BODY_KINDS}, got {list(watched)}", "watches"
        )
    return watched


class TablePlane(Obstacle):
    """The table: the half-space z ≥ ``height``, watching every body kind by default.

    d = z − height for each box corner and for the bottom point of each sphere.
    """

    def __init__(self, height: float = 0.0, name: str = "table", watches: Sequence[str] = BODY_KINDS) -> None:
        try:
            self.height = float(height)
        except (TypeError, ValueError):
            raise InvalidInputError(f"height must be a number (m), got {height!r}", "height") from None
        if not np.isfinite(self.height):
            raise InvalidInputError(f"height must be finite, got {height!r}", "height")
        self.name = name
        self.watches = _check_watches(watches)

    _UP = np.array([0.0, 0.0, 1.0])

    def proximities(self, body: Body, within: float) -> list[Proximity]:
        if body.shape == "sphere":
            if float(body.translation[2]) - float(body.size[0]) - self.height >= within:
                return []  # the same test as below, without building the point
            bottom = body.lowest_point()
            gap = float(bottom[2] - self.height)
            return [Proximity(gap, bottom, self._UP, f"{body.name}/{self.name}")] if gap < within else []
        # The lowest corner is at z_c − Σ hᵢ |Rzᵢ|: most bodies are far above the table.
        r0, r1, r2 = body.rotation[2].tolist()
        e0, e1, e2 = body.size.tolist()
        lowest = float(body.translation[2]) - (abs(r0) * (e0 / 2.0) + abs(r1) * (e1 / 2.0) + abs(r2) * (e2 / 2.0))
        if lowest - self.height >= within:
            return []
        corners = body.vertices()
        gaps = corners[:, 2] - self.height
        return [
            Proximity(float(gaps[i]), corners[i], self._UP, f"{body.name}/{self.name}:c{i}")
            for i in np.flatnonzero(gaps < within)
        ]

    def distance(self, body: Body) -> float:
        return float(body.lowest_point()[2] - self.height)

    def __repr__(self) -> str:
        return f"TablePlane(height={self.height:g})"


def _fcl():
    import fcl  # lazy: the package imports fast without collision support in use

    return fcl


def convex_pieces(mesh: Any, count: int = 8) -> list[tuple[Array, Array]]:
    """Convex hulls of ``count`` slabs of a closed mesh along its longest axis.

    Each slab's hull is the hull of the mesh vertices inside it and of the mesh's cross
    sections at its two planes, i.e. exactly the convex hull of that slab of the solid;
    the union of the hulls contains the object.

    Returns:
        a list of (vertices (V, 3), faces (F, 3)) hulls.
    """
    import trimesh

    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    axis = int(np.argmax(mesh.extents))
    low, high = float(mesh.bounds[0, axis]), float(mesh.bounds[1, axis])
    edges = np.linspace(low, high, int(count) + 1)
    normal = np.zeros(3)
    normal[axis] = 1.0
    sections: list[Array] = []
    for index, value in enumerate(edges):
        if index in (0, len(edges) - 1):
            sections.append(np.empty((0, 3)))
            continue
        origin = np.zeros(3)
        origin[axis] = value
        path = mesh.section(plane_origin=origin, plane_normal=normal)
        sections.append(np.empty((0, 3)) if path is None else np.asarray(path.vertices, dtype=np.float64))
    pieces = []
    coordinate = vertices[:, axis]
    for index in range(int(count)):
        lo, hi = edges[index], edges[index + 1]
        inside = vertices[(coordinate >= lo) & (coordinate <= hi)]
        points = np.vstack([inside, sections[index], sections[index + 1]])
        if points.shape[0] < 4:
            continue
        try:
            hull = trimesh.convex.convex_hull(points)
        except Exception:  # qhull refuses flat slabs: they add nothing to the union
            continue
        if hull.volume <= 0:
            continue
        pieces.append((np.asarray(hull.vertices, dtype=np.float64), np.asarray(hull.faces, dtype=np.int64)))
    if not pieces:
        raise MeshError("could not split the mesh into convex pieces (is it a closed solid?)")
    return pieces


class ObjectObstacle(Obstacle):
    """The grasped object as an obstacle for the palm and links.

    Args:
        shape: an analytic surface (``Sphere``, ``Ellipsoid``, ``Box``, ``Cylinder``: the
            *object* inside it is used, not the offset surface), a surface with a
            ``mesh`` attribute (an offset mesh surface), or a ``trimesh.Trimesh``.
        name: label of the obstacle in row labels.
        watches: body kinds checked (default palm and links).
        pieces: slabs for the convex decomposition of a mesh (ignored for primitives).
    """

    def __init__(
        self,
        shape: Any,
        name: str = "object",
        watches: Sequence[str] = ("palm", "link"),
        pieces: int = 8,
    ) -> None:
        fcl = _fcl()
        self.name = name
        self.watches = _check_watches(watches)
        self._surface = shape if hasattr(shape, "query") else None
        self._request = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
        self._body_objects: dict[tuple[str, str, tuple[float, ...]], Any] = {}
        self._mesh = None
        self._exact = None
        primitive = self._primitive(shape, fcl)
        self._field = None
        if primitive is not None:
            geometry, centre, bounds = primitive
            self._field = field_for(shape)
            self._pieces = [fcl.CollisionObject(geometry, fcl.Transform(np.eye(3), centre))]
            self._piece_bounds = [bounds]
            self._piece_centres = [centre]
            self.kind = "primitive"
            self._piece_limits = self._limits_of(self._piece_bounds)
            return
        mesh = getattr(shape, "mesh", shape)
        if not hasattr(mesh, "vertices") or not hasattr(mesh, "faces"):
            raise InvalidInputError(
                f"cannot make an obstacle of {type(shape).__name__}: give an analytic surface, an offset mesh "
                "surface or a trimesh.Trimesh",
                "shape",
            )
        if int(pieces) != pieces or pieces < 1:
            raise InvalidInputError(f"pieces must be a positive integer, got {pieces!r}", "pieces")
        self._mesh = mesh
        self._pieces, self._piece_bounds, self._piece_centres = [], [], []
        self._piece_planes: list[tuple[Array, Array]] = []
        for vertices, faces in convex_pieces(mesh, int(pieces)):
            corners = vertices[faces]
            normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            self._piece_planes.append((normals, np.einsum("ij,ij->i", normals, corners[:, 0])))
            flat = np.hstack([np.full((faces.shape[0], 1), 3), faces]).ravel()
            convex = fcl.Convex(vertices, faces.shape[0], flat)
            self._pieces.append(fcl.CollisionObject(convex, fcl.Transform()))
            self._piece_bounds.append(np.stack([vertices.min(axis=0), vertices.max(axis=0)]))
            self._piece_centres.append(vertices.mean(axis=0))
        self.kind = "mesh"
        self._piece_limits = self._limits_of(self._piece_bounds)

    @staticmethod
    def _limits_of(bounds: list[Array]) -> list[tuple[list[float], list[float]]]:
        """The pieces' bounding boxes as float lists (the broad phase runs on floats)."""
        return [(low.tolist(), high.tolist()) for low, high in bounds]

    @classmethod
    def from_surface(cls, surface: Any, **options: Any) -> "ObjectObstacle":
        """The obstacle of the object a surface offsets (same as the constructor)."""
        return cls(surface, **options)

    @staticmethod
    def _primitive(shape: Any, fcl) -> tuple[Any, Array, Array] | None:
        from ..surfaces.analytic import Box, Cylinder, Ellipsoid, Sphere

        if isinstance(shape, Sphere):
            geometry, half = fcl.Sphere(shape.radius), np.full(3, shape.radius)
        elif isinstance(shape, Ellipsoid):
            geometry, half = fcl.Ellipsoid(*shape.semi_axes), shape.semi_axes.copy()
        elif isinstance(shape, Box):
            geometry, half = fcl.Box(*shape.extents), shape.half_extents.copy()
        elif isinstance(shape, Cylinder):
            geometry = fcl.Cylinder(shape.radius, shape.height)
            half = np.array([shape.radius, shape.radius, shape.height / 2.0])
        else:
            return None
        centre = np.asarray(shape.center, dtype=np.float64).copy()
        return geometry, centre, np.stack([centre - half, centre + half])

    @property
    def piece_count(self) -> int:
        """Number of convex pieces (1 for a primitive)."""
        return len(self._pieces)

    def _body_object(self, body: Body):
        fcl = _fcl()
        key = (body.name, body.shape, body.size.tobytes())
        cached = self._body_objects.get(key)
        if cached is None:
            geometry = fcl.Sphere(float(body.size[0])) if body.shape == "sphere" else fcl.Box(*body.size)
            cached = fcl.CollisionObject(geometry, fcl.Transform())
            self._body_objects[key] = cached
        cached.setRotation(body.rotation)
        cached.setTranslation(body.translation)
        return cached

    def _normal(self, body_point: Array, obstacle_point: Array, distance: float, piece: int) -> Array:
        gap = body_point - obstacle_point
        g0, g1, g2 = gap.tolist()
        if abs(distance) > _DEGENERATE and math.sqrt(g0 * g0 + g1 * g1 + g2 * g2) > _DEGENERATE:
            return gap / distance
        # Touching: the witness points coincide. The object's outward normal there is the
        # direction of increasing distance.
        if self._surface is not None:
            return np.asarray(self._surface.query(body_point).normal[0], dtype=np.float64)
        direction = body_point - self._piece_centres[piece]
        return direction / max(float(np.linalg.norm(direction)), 1e-300)

    def _piece_distance(self, body_object, piece: int) -> tuple[float, Array, Array]:
        fcl = _fcl()
        result = fcl.DistanceResult()  # fresh: a reused result keeps stale nearest points
        distance = float(fcl.distance(body_object, self._pieces[piece], self._request, result))
        return distance, np.asarray(result.nearest_points[0], dtype=np.float64), np.asarray(
            result.nearest_points[1], dtype=np.float64
        )

    def _refine(self, body: Body, body_point: Array) -> tuple[float, Array, Array] | None:
        """The exact pair for a body clear of an analytic object (FCL's is approximate on
        curved shapes; see :mod:`graspqp.limits._distance`), or None to keep FCL's."""
        if body.shape == "sphere":
            on_object = self._field.closest(body.translation)
            gap = body.translation - on_object
            length = float(np.sqrt(gap @ gap))
            radius = float(body.size[0])
            if length <= radius:
                return None
            return length - radius, body.translation - gap * (radius / length), on_object
        return polish_box_distance(self._field, body.rotation, body.translation, body.size / 2.0, body_point)

    def _lower_bound(self, body: Body, piece: int) -> float:
        """A lower bound of the body-piece distance from half-spaces containing the piece.

        For a half-space {x : n·x ≤ b} ⊇ piece, d(body, piece) ≥ n·c − b − support(n), c the
        body centre and support(n) = Σ hᵢ |n·rᵢ| for a box (r its axes, h its half sides),
        the radius for a sphere. Primitives use the tangent plane at the object point
        closest to c; meshes every face plane of the piece's hull.
        """
        centre = body.translation
        if self._field is not None:
            value, normal = self._field.signed_point(centre)
            if body.shape == "sphere":
                return value - float(body.size[0])
            n0, n1, n2 = normal.tolist()
            (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = body.rotation.tolist()
            e0, e1, e2 = body.size.tolist()
            return value - 0.5 * (e0 * abs(n0 * r00 + n1 * r10 + n2 * r20) + e1 * abs(n0 * r01 + n1 * r11 + n2 * r21)
                                  + e2 * abs(n0 * r02 + n1 * r12 + n2 * r22))
        normals, offsets = self._piece_planes[piece]
        if body.shape == "sphere":
            support = np.full(normals.shape[0], float(body.size[0]))
        else:
            support = np.abs(normals @ body.rotation) @ (body.size / 2.0)
        return float(np.max(normals @ centre - offsets - support))

    def _corner_distances(self, corners: Array, piece: int) -> tuple[Array, Array]:
        """(signed distances, normals) of points to one piece: exact for primitives; for a
        mesh piece the largest face-plane value, exact inside and a lower bound outside."""
        if self._field is not None:
            return self._field.signed(corners)
        normals, offsets = self._piece_planes[piece]
        values = corners @ normals.T - offsets
        best = np.argmax(values, axis=1)
        return values[np.arange(corners.shape[0]), best], normals[best]

    def proximities(self, body: Body, within: float) -> list[Proximity]:
        """The closest pair of each nearby piece, plus each box corner closer than ``within``.

        The corner rows matter when a face of the body lies along the object (face
        contact): the closest pair then jumps between the face's corners, and one row for
        the current witness does not stop a rotation from dipping another corner in.
        """
        return self.proximities_of((body,), within)[0]

    def proximities_of(self, bodies: Sequence[Body], within: float) -> list[list[Proximity]]:
        """:meth:`proximities` of several bodies, in order; on a primitive the corner
        distances of every body are evaluated in one call of the distance field (each
        call costs tens of µs of numpy overhead whatever the number of points)."""
        found: list[list[Proximity]] = []
        # (body index, insert position, label, corners, witness point) of the corner
        # rows still to evaluate on the primitive.
        pending: list[tuple[int, int, str, Array, Array]] = []
        for index, body in enumerate(bodies):
            rows: list[Proximity] = []
            found.append(rows)
            centre, radius = body.translation.tolist(), body.radius
            candidates = []
            for piece, (low, high) in enumerate(self._piece_limits):
                # Broad phase: the body's bounding sphere against the piece's bounding box,
                # then a separating half-space of the (convex) piece.
                outside = [c - min(max(c, lo), hi) for c, lo, hi in zip(centre, low, high)]
                gap = math.sqrt(outside[0] * outside[0] + outside[1] * outside[1] + outside[2] * outside[2]) - radius
                if gap < within and self._lower_bound(body, piece) < within:
                    candidates.append(piece)
            if not candidates:
                continue
            body_object = self._body_object(body)
            for piece in candidates:
                distance, body_point, obstacle_point = self._piece_distance(body_object, piece)
                if self._field is not None and distance > _DEGENERATE:
                    exact = self._refine(body, body_point)
                    if exact is not None:
                        distance, body_point, obstacle_point = exact
                if distance >= within:
                    continue
                label = f"{body.name}/{self.name}" + (f":p{piece}" if len(self._pieces) > 1 else "")
                normal = self._normal(body_point, obstacle_point, distance, piece)
                rows.append(Proximity(distance, body_point, normal, label))
                if body.shape != "box":
                    continue
                if self._field is not None:
                    pending.append((index, len(rows), label, body.vertices(), body_point))
                else:
                    corners = body.vertices()
                    values, normals = self._corner_distances(corners, piece)
                    rows.extend(self._corner_rows(corners, values, normals, within, body_point, label))
        if pending:
            corners = np.concatenate([item[3] for item in pending])
            witnesses = np.repeat(np.array([item[4] for item in pending]), 8, axis=0)
            values, normals = self._field.signed(corners)
            rows_by_body: dict[int, list[Proximity]] = {}
            for i in self._near_corners(corners, values, within, witnesses).tolist():
                number, corner = divmod(i, 8)
                rows_by_body.setdefault(number, []).append(
                    Proximity(float(values[i]), corners[i], normals[i], f"{pending[number][2]}:c{corner}"))
            # Later insertions first, so the earlier positions stay valid.
            for number in sorted(rows_by_body, reverse=True):
                index, position = pending[number][0], pending[number][1]
                found[index][position:position] = rows_by_body[number]
        return found

    @staticmethod
    def _near_corners(corners: Array, values: Array, within: float, witnesses: Array) -> Array:
        """Indices of the corners closer than ``within``, except each closest pair's witness
        itself (the same row twice)."""
        near = values < within
        offsets = corners - witnesses
        near &= np.einsum("ij,ij->i", offsets, offsets) >= 1e-18
        return np.flatnonzero(near)

    @staticmethod
    def _corner_rows(corners: Array, values: Array, normals: Array, within: float, body_point: Array,
                     label: str) -> list[Proximity]:
        """The corner rows of a box: each corner closer than ``within``, except the closest
        pair's witness itself (the same row twice)."""
        near = ObjectObstacle._near_corners(corners, values, within, body_point)
        return [Proximity(float(values[i]), corners[i], normals[i], f"{label}:c{i}") for i in near.tolist()]

    def approximate_distance(self, body: Body) -> float:
        """Signed distance to the union of the convex pieces (exact for primitives; a lower
        bound of :meth:`distance` for meshes)."""
        body_object = self._body_object(body)
        best = np.inf
        for piece in range(len(self._pieces)):
            distance, body_point, _ = self._piece_distance(body_object, piece)
            if self._field is not None and distance > _DEGENERATE:
                exact = self._refine(body, body_point)
                if exact is not None:
                    distance = exact[0]
            best = min(best, distance)
        return float(best)

    def distance(self, body: Body) -> float:
        """Exact signed distance: FCL on the primitive, or on the mesh itself.

        For a mesh, a body that intersects it gets minus the largest penetration depth
        of FCL's contacts (the mesh BVH gives no signed distance).
        """
        if self._mesh is None:
            return self.approximate_distance(body)
        fcl = _fcl()
        if self._exact is None:
            model = fcl.BVHModel()
            vertices = np.asarray(self._mesh.vertices, dtype=np.float64)
            faces = np.asarray(self._mesh.faces, dtype=np.int64)
            model.beginModel(len(vertices), len(faces))
            model.addSubModel(vertices, faces)
            model.endModel()
            self._exact = fcl.CollisionObject(model, fcl.Transform())
        body_object = self._body_object(body)
        request = fcl.CollisionRequest(enable_contact=True, num_max_contacts=10_000)
        result = fcl.CollisionResult()
        if fcl.collide(body_object, self._exact, request, result) > 0 or result.is_collision:
            depths = [float(contact.penetration_depth) for contact in result.contacts]
            return -max(max(depths, default=0.0), 0.0)
        if self._contains(body.translation):
            # Wholly inside the mesh (no surface crossing): as deep as the nearest wall.
            distance_result = fcl.DistanceResult()
            gap = fcl.distance(body_object, self._exact, fcl.DistanceRequest(enable_nearest_points=True), distance_result)
            return -float(gap)
        distance_result = fcl.DistanceResult()
        return float(
            fcl.distance(body_object, self._exact, fcl.DistanceRequest(enable_nearest_points=True), distance_result)
        )

    def _contains(self, point: Array) -> bool:
        return bool(self._mesh.contains(point[None, :])[0])

    def __repr__(self) -> str:
        return f"ObjectObstacle({self.kind}, pieces={len(self._pieces)})"


class CollisionLimit(Limit):
    """Velocity dampers −∇d_j·Δq ≤ ξ (d_j − d_safe) for every watched (body, obstacle) pair
    closer than ``detection_distance`` (see the module docstring).

    Args:
        obstacles: :class:`Obstacle` instances (e.g. an :class:`ObjectObstacle` and a
            :class:`TablePlane`).
        gain: ξ in (0, 1].
        safety_distance: d_safe (m), one number or a mapping per body kind (default
            :data:`DEFAULT_SAFETY_DISTANCE`).
        detection_distance: pairs farther than this (m) give no row; must exceed every
            d_safe.
    """

    name = "collision"
    softenable = True

    def __init__(
        self,
        obstacles: Sequence[Obstacle],
        gain: float = 0.5,
        safety_distance: float | Mapping[str, float] | None = None,
        detection_distance: float = 0.03,
    ) -> None:
        self.obstacles = tuple(obstacles)
        if not self.obstacles or not all(isinstance(o, Obstacle) for o in self.obstacles):
            raise InvalidInputError("obstacles must be a non-empty sequence of Obstacle instances", "obstacles")
        gain = as_positive(gain, "gain")
        if gain > 1.0:
            raise InvalidInputError(f"gain must be in (0, 1], got {gain!r}", "gain")
        self.gain = gain
        if safety_distance is None:
            margins = dict(DEFAULT_SAFETY_DISTANCE)
        elif isinstance(safety_distance, Mapping):
            margins = dict(DEFAULT_SAFETY_DISTANCE)
            for kind, value in safety_distance.items():
                if kind not in BODY_KINDS:
                    raise InvalidInputError(f"unknown body kind {kind!r} in safety_distance", "safety_distance")
                margins[kind] = as_positive(value, "safety_distance", allow_zero=True)
        else:
            value = as_positive(safety_distance, "safety_distance", allow_zero=True)
            margins = {kind: value for kind in BODY_KINDS}
        self.safety_distance = margins
        self.detection_distance = as_positive(detection_distance, "detection_distance")
        if self.detection_distance <= max(margins.values()):
            raise InvalidInputError(
                f"detection_distance ({self.detection_distance:g} m) must exceed every safety distance "
                f"({max(margins.values()):g} m)",
                "detection_distance",
            )
        self._needs_fingertips = any("fingertip" in o.watches for o in self.obstacles)

    def proximities(self, hand, q: Array, within: float | None = None) -> list[tuple[Body, Proximity]]:
        """Every watched (body, proximity) closer than ``within`` (default the detection distance)."""
        limit = self.detection_distance if within is None else within
        bodies = hand.bodies(q, include_fingertips=self._needs_fingertips)
        per_obstacle = []
        for obstacle in self.obstacles:
            watched = [body for body in bodies if body.kind in obstacle.watches]
            per_obstacle.append(dict(zip((body.name for body in watched), obstacle.proximities_of(watched, limit))))
        found = []
        # Rows body by body, then obstacle by obstacle.
        for body in bodies:
            for rows in per_obstacle:
                found.extend((body, proximity) for proximity in rows.get(body.name, ()))
        return found

    def compute(self, hand, q: Array) -> Constraint:
        found = self.proximities(hand, q)
        if not found:
            return Constraint(np.zeros((0, hand.dof)), np.zeros(0), (), np.zeros(0, dtype=bool), {"distances": {}})
        names, points, normals, distances, margins, labels = [], [], [], [], [], []
        for body, proximity in found:
            names.append(body.name)
            points.append(proximity.point)
            normals.append(proximity.normal)
            distances.append(proximity.distance)
            margins.append(self.safety_distance[body.kind])
            labels.append(f"collision:{proximity.label}")
        gradients = hand.point_gradients(q, names, np.array(points), np.array(normals))
        distance = np.array(distances)
        labels_tuple = tuple(labels)
        return Constraint(-gradients, self.gain * (distance - np.array(margins)), labels_tuple,
                          np.ones(len(found), dtype=bool), {"distances": dict(zip(labels_tuple, distances))})

    def clearances(self, hand, q: ArrayLike, exact: bool = True) -> dict[str, float]:
        """Signed distance of every watched (body, obstacle) pair at q, however far.

        Args:
            exact: use :meth:`Obstacle.distance` (the mesh itself) rather than the convex
                pieces the limit linearizes.
        """
        q = hand.check_configuration(q)
        result = {}
        for body in hand.bodies(q, include_fingertips=self._needs_fingertips):
            for obstacle in self.obstacles:
                if body.kind in obstacle.watches:
                    if exact or not isinstance(obstacle, ObjectObstacle):
                        value = obstacle.distance(body)
                    else:
                        value = obstacle.approximate_distance(body)
                    result[f"{body.name}/{obstacle.name}"] = value
        return result

    def __repr__(self) -> str:
        return (
            f"CollisionLimit({list(self.obstacles)}, gain={self.gain:g}, "
            f"detection_distance={self.detection_distance:g})"
        )
