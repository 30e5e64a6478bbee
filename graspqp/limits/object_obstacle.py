"""The grasped object as an obstacle: body-to-object signed distances for the collision limits.

Analytic shapes become FCL primitives (exact signed distance by GJK/EPA), and a body clear
of one is polished to the exact closest pair on the solid (:mod:`graspqp.geometry.polish`,
with the solid's closest points and Hessians from :mod:`graspqp.geometry.solids`). A mesh
is split into convex pieces, the convex hulls of ``pieces`` slabs along its longest axis
(:func:`graspqp.geometry.meshes.convex_pieces`); their union contains the object, so the
distance used by the limit is a lower bound of the true one (conservative: concavities
within a slab are filled). FCL on the raw mesh costs 0.5–7 ms per body on 16k-face scans,
the slab hulls ~5–10 µs each (:mod:`graspqp.limits.hull_distance`'s exact GJK where the
body is clear of a piece, FCL's signed distance where it touches one).
:meth:`ObjectObstacle.distance` gives the exact signed distance to the mesh itself, for
verification.

By default the obstacle watches palms and links, not the fingertip spheres, which touch the
object by design. Besides the closest pair, each box corner within the detection distance
gets its own row (point-to-object distance: exact on primitives, the largest face-plane
value of the hull piece on meshes, a lower bound), so a face lying along the object cannot
be tilted into it about the current witness point; on a mesh, each box edge nearer a sharp
edge of a hull piece than its corners are gets one more (:mod:`graspqp.limits.piece_edges`:
a box edge crossing the piece's edge between two corners that stay outside).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError
from ..geometry.meshes import convex_pieces
from ..geometry.polish import polish_box_distance
from ..geometry.solids import BoxSolid, CylinderSolid, EllipsoidSolid, Solid, SphereSolid
from ..hands.base import Body
from .hull_distance import BodyHullDistance
from .piece_edges import PieceEdges
from .piece_planes import PiecePlanes
from .mesh_rows import MeshBoxRows
from .proximity import EMPTY_ROWS, Obstacle, Proximity, ProximityRows, check_watches

__all__ = ["ObjectObstacle"]

Array = NDArray[np.float64]

# Witness points closer than this (m) give no usable direction; another source is used.
_DEGENERATE = 1e-9


def _fcl():
    import fcl  # lazy: the package imports fast without collision support in use

    return fcl


class ObjectObstacle(Obstacle):
    """The grasped object as an obstacle for the palm and links.

    Args:
        shape: an analytic surface (``Sphere``, ``Ellipsoid``, ``Box``, ``Cylinder``: the
            *object* inside it, its ``solid``, is used, not the offset surface), a
            :class:`~graspqp.geometry.solids.Solid`, a surface with a ``mesh`` attribute
            (an offset mesh surface), or a ``trimesh.Trimesh``.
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
        self.watches = check_watches(watches)
        self._surface = shape if hasattr(shape, "query") else None
        solid = shape if isinstance(shape, Solid) else getattr(shape, "solid", None)
        self._solid: Solid | None = solid if isinstance(solid, Solid) else None
        self._request = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
        self._body_objects: dict[tuple[str, str, tuple[float, ...]], Any] = {}
        self._mesh = None
        self._exact = None
        if self._solid is not None:
            geometry, centre, bounds = self._primitive(self._solid, fcl)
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
        convex_pieces_vertices = convex_pieces(mesh, int(pieces))
        for vertices, faces in convex_pieces_vertices:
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
        self._planes = PiecePlanes(self._piece_planes, [piece[0] for piece in convex_pieces_vertices])
        self._mesh_rows = MeshBoxRows(self._planes, self.name, edges=PieceEdges(convex_pieces_vertices, self._piece_planes))
        self._hull_distance = BodyHullDistance([piece[0] for piece in convex_pieces_vertices])

    @staticmethod
    def _limits_of(bounds: list[Array]) -> list[tuple[list[float], list[float]]]:
        """The pieces' bounding boxes as float lists (the broad phase runs on floats)."""
        return [(low.tolist(), high.tolist()) for low, high in bounds]

    @classmethod
    def from_surface(cls, surface: Any, **options: Any) -> "ObjectObstacle":
        """The obstacle of the object a surface offsets (same as the constructor)."""
        return cls(surface, **options)

    @staticmethod
    def _primitive(solid: Solid, fcl) -> tuple[Any, Array, Array]:
        """The solid as an FCL geometry, its centre and its bounds."""
        if isinstance(solid, SphereSolid):
            geometry = fcl.Sphere(solid.radius)
        elif isinstance(solid, EllipsoidSolid):
            geometry = fcl.Ellipsoid(*solid.semi_axes)
        elif isinstance(solid, BoxSolid):
            geometry = fcl.Box(*solid.extents)
        elif isinstance(solid, CylinderSolid):
            geometry = fcl.Cylinder(solid.radius, solid.height)
        else:
            raise InvalidInputError(f"no FCL geometry for the solid {type(solid).__name__}", "shape")
        return geometry, solid.center.copy(), solid.bounds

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
        """n̂ = (w − o)/d, the direction of increasing distance (the object's normal when w = o)."""
        # Component by component in Python floats: the same IEEE subtraction and division
        # as numpy's elementwise ones, without three temporaries (this runs ~10 times a step).
        b0, b1, b2 = body_point.tolist()
        o0, o1, o2 = obstacle_point.tolist()
        g0, g1, g2 = b0 - o0, b1 - o1, b2 - o2
        if abs(distance) > _DEGENERATE and math.sqrt(g0 * g0 + g1 * g1 + g2 * g2) > _DEGENERATE:
            return np.array((g0 / distance, g1 / distance, g2 / distance))
        # Touching: the witness points coincide. The object's outward normal there is the
        # direction of increasing distance.
        if self._solid is not None:
            return np.array(self._solid.nearest(tuple(body_point.tolist()))[1])
        if self._surface is not None:
            return np.asarray(self._surface.query(body_point).normal[0], dtype=np.float64)
        direction = body_point - self._piece_centres[piece]
        return direction / max(float(np.linalg.norm(direction)), 1e-300)

    def _piece_distance(self, body: Body, body_object, piece: int) -> tuple[float, Array, Array]:
        """(d, w, o): exact GJK on a separated mesh piece (FCL's overestimates it), else FCL's signed distance."""
        if self._mesh is not None:
            separated = self._hull_distance.pair(body, piece)
            if separated is not None:
                return separated
        fcl = _fcl()
        result = fcl.DistanceResult()  # fresh: a reused result keeps stale nearest points
        distance = float(fcl.distance(body_object, self._pieces[piece], self._request, result))
        body_point, obstacle_point = result.nearest_points  # fresh float64 arrays at each read of the property
        return distance, body_point, obstacle_point

    def _refine(self, body: Body, body_point: Array) -> tuple[float, Array, Array] | None:
        """The exact pair for a body clear of an analytic object (FCL's is approximate on
        curved shapes; see :mod:`graspqp.geometry.polish`), or None to keep FCL's."""
        assert self._solid is not None
        if body.shape == "sphere":
            on_object = np.array(self._solid.closest_point(tuple(body.translation.tolist())))
            gap = body.translation - on_object
            length = float(np.sqrt(gap @ gap))
            radius = float(body.size[0])
            if length <= radius:
                return None
            return length - radius, body.translation - gap * (radius / length), on_object
        return polish_box_distance(self._solid, body.rotation, body.translation, body.size / 2.0, body_point)

    def _lower_bound(self, body: Body, piece: int) -> float:
        """A lower bound of the body-piece distance from half-spaces containing the piece.

        For a half-space {x : n·x ≤ b} ⊇ piece, d(body, piece) ≥ n·c − b − support(n), c the
        body centre and support(n) = Σ hᵢ |n·rᵢ| for a box (r its axes, h its half sides),
        the radius for a sphere. Primitives use the tangent plane at the object point
        closest to c; meshes every face plane of the piece's hull.
        """
        centre = body.translation
        if self._solid is not None:
            value, (n0, n1, n2), _ = self._solid.nearest(tuple(centre.tolist()))
            if body.shape == "sphere":
                return value - float(body.size[0])
            (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = body.rotation.tolist()
            e0, e1, e2 = body.size.tolist()
            return value - 0.5 * (e0 * abs(n0 * r00 + n1 * r10 + n2 * r20) + e1 * abs(n0 * r01 + n1 * r11 + n2 * r21)
                                  + e2 * abs(n0 * r02 + n1 * r12 + n2 * r22))
        normals, offsets = self._planes.planes[piece]
        if body.shape == "sphere":
            support = np.full(normals.shape[0], float(body.size[0]))
        else:
            support = np.abs(normals @ body.rotation) @ (body.size / 2.0)
        return float(np.max(normals @ centre - offsets - support))

    def _corner_distances(self, corners: Array, piece: int) -> tuple[Array, Array]:
        """(signed distances, normals) of points to one piece: exact for primitives; for a
        mesh piece the largest face-plane value, exact inside and a lower bound outside."""
        if self._solid is not None:
            return self._solid.nearest_points(corners)[:2]
        values, normals = self._planes.point_maxima(corners, np.array([piece]))
        return values[0], normals[0]

    def proximities(self, body: Body, within: float) -> list[Proximity]:
        """The closest pair of each nearby piece, plus each box corner closer than ``within``.

        The corner rows matter when a face of the body lies along the object (face
        contact): the closest pair then jumps between the face's corners, and one row for
        the current witness does not stop a rotation from dipping another corner in.
        """
        return self.proximities_of((body,), within)[0]

    def proximities_of(self, bodies: Sequence[Body], within: float | Sequence[float]) -> list[list[Proximity]]:
        """:meth:`proximities` of several bodies, in order (``within`` one number, or one per
        body); on a primitive the corner distances of every body are evaluated in one call of
        the distance field (each call costs tens of µs of numpy overhead whatever the number
        of points)."""
        found: list[list[Proximity]] = []
        limits = [float(within)] * len(bodies) if np.ndim(within) == 0 else [float(v) for v in within]
        # (body index, insert position, label, corners, witness point, within) of the corner
        # rows still to evaluate on the primitive.
        pending: list[tuple[int, int, str, Array, Array, float]] = []
        for index, (body, limit) in enumerate(zip(bodies, limits)):
            rows: list[Proximity] = []
            found.append(rows)
            candidates = self._candidates(body, limit)
            if not candidates:
                continue
            body_object = self._body_object(body)
            edge_rows: list[Proximity] = []  # after every piece's rows, as MeshBoxRows puts them
            for piece in candidates:
                distance, body_point, obstacle_point = self._piece_distance(body, body_object, piece)
                if self._solid is not None and distance > _DEGENERATE:
                    exact = self._refine(body, body_point)
                    if exact is not None:
                        distance, body_point, obstacle_point = exact
                if distance >= limit:
                    continue
                label = f"{body.name}/{self.name}" + (f":p{piece}" if len(self._pieces) > 1 else "")
                normal = self._normal(body_point, obstacle_point, distance, piece)
                rows.append(Proximity(distance, body_point, normal, label))
                if body.shape != "box":
                    continue
                if self._solid is not None:
                    pending.append((index, len(rows), label, body.vertices(), body_point, limit))
                else:
                    corners = body.vertices()
                    values, normals = self._corner_distances(corners, piece)
                    rows.extend(self._corner_rows(corners, values, normals, limit, body_point, label))
                    edges = self._mesh_rows.edge_rows(body.name, corners, values, distance, body_point, piece,
                                                             limit)
                    edge_rows.extend(Proximity(float(d), p, n, lab) for d, p, n, lab in
                                     zip(edges.distance, edges.point, edges.normal, edges.labels))
            rows.extend(edge_rows)
        if pending:
            self._insert_primitive_corners(found, pending)
        return found

    def _candidates(self, body: Body, within: float) -> list[int]:
        """The pieces that may be within ``within`` of ``body``.

        Broad phase: the body's bounding sphere against the piece's bounding box, then a
        separating half-space of the (convex) piece (:meth:`_lower_bound`); for a box near
        a mesh both run in :meth:`PiecePlanes.box_lower_bounds`.
        """
        if self._mesh is not None and body.shape == "box":
            bounds = self._planes.box_lower_bounds(body.translation, body.rotation, body.size / 2.0, body.radius,
                                                   within)
            return np.flatnonzero(bounds < within).tolist()
        centre, radius = body.translation.tolist(), body.radius
        candidates = []
        for piece, (low, high) in enumerate(self._piece_limits):
            outside = [c - min(max(c, lo), hi) for c, lo, hi in zip(centre, low, high)]
            gap = math.sqrt(outside[0] * outside[0] + outside[1] * outside[1] + outside[2] * outside[2]) - radius
            if gap < within and self._lower_bound(body, piece) < within:
                candidates.append(piece)
        return candidates

    def _insert_primitive_corners(self, found: list[list[Proximity]],
                                  pending: list[tuple[int, int, str, Array, Array, float]]) -> None:
        """Evaluate the pending corner rows on the primitive in one call and insert them after
        their closest pair's row (each body's corners below its own ``within``)."""
        corners = np.concatenate([item[3] for item in pending])
        witnesses = np.repeat(np.array([item[4] for item in pending]), 8, axis=0)
        limits = np.repeat(np.array([item[5] for item in pending]), 8)
        values, normals, _ = self._solid.nearest_points(corners)
        rows_by_body: dict[int, list[Proximity]] = {}
        for i in self._near_corners(corners, values, limits, witnesses).tolist():
            number, corner = divmod(i, 8)
            rows_by_body.setdefault(number, []).append(
                Proximity(float(values[i]), corners[i], normals[i], f"{pending[number][2]}:c{corner}"))
        # Later insertions first, so the earlier positions stay valid.
        for number in sorted(rows_by_body, reverse=True):
            index, position = pending[number][0], pending[number][1]
            found[index][position:position] = rows_by_body[number]

    def rows_of(self, bodies: Sequence[Body], within: float, near: Sequence[float] | None = None
                ) -> list[ProximityRows]:
        """:meth:`proximities_of` as arrays; boxes near a mesh take the array path
        (:class:`~graspqp.limits.mesh_rows.MeshBoxRows`), the rest are converted.

        ``near`` (one per body, each ≤ ``within``; default ``within``) is each body's rows'
        threshold (:mod:`graspqp.limits.row_pruning`): the rows below it are the rows of
        ``near = within``, and every row left out is ≥ it. On primitives and for spheres
        (rows whose distances are exact, or a pair alone) it is the detection distance itself;
        boxes near a mesh still gate each piece by ``within`` (:meth:`MeshBoxRows.rows_of`).
        """
        limits = [within] * len(bodies) if near is None else [min(within, float(v)) for v in near]
        if self._mesh is None:
            return [ProximityRows.of(found) for found in self.proximities_of(bodies, limits)]
        boxes = [body for body in bodies if body.shape == "box"]
        box_limits = [limit for body, limit in zip(bodies, limits) if body.shape == "box"]
        by_name = dict(zip((body.name for body in boxes),
                           self._mesh_rows.rows_of(boxes, within, self._closest_pair, box_limits)))
        return [by_name[body.name] if body.shape == "box" else ProximityRows.of(self.proximities(body, limit))
                for body, limit in zip(bodies, limits)]

    def _closest_pair(self, body: Body, pieces: Sequence[int]) -> list[tuple[float, Array, Array]]:
        """(d, witness on the body, unit ∂d/∂w) of a body and each mesh piece (:meth:`_piece_distance`)."""
        body_object = self._body_object(body)
        pairs = []
        for piece in pieces:
            distance, body_point, obstacle_point = self._piece_distance(body, body_object, piece)
            pairs.append((distance, body_point, self._normal(body_point, obstacle_point, distance, piece)))
        return pairs

    @staticmethod
    def _near_corners(corners: Array, values: Array, within: float | Array, witnesses: Array) -> Array:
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
            distance, body_point, _ = self._piece_distance(body, body_object, piece)
            if self._solid is not None and distance > _DEGENERATE:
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
