"""The extruded (offset) surface of a triangle mesh: where a rounded fingertip's centre moves.

A fingertip of radius rho touching a mesh M has its centre on S_rho = {x : dist(x, M) = rho}
(paper, Fig. 2). For a query point x with closest mesh point p:

* the physical contact is ``contact = p``;
* the outward normal is n̂ = (x − p)/‖x − p‖ outside the object and −(x − p)/‖x − p‖ inside
  it (x − p then points inwards); on the mesh itself (‖x − p‖ ≈ 0) it is the
  angle-weighted pseudonormal of the feature holding p;
* the closest point of S_rho is ``point = p + rho n̂`` and the signed distance is
  ``distance = ±‖x − p‖ − rho`` (+ outside, − inside);
* on the mesh itself (‖x − p‖ below 1e-12 of the mesh's size) p is snapped to the vertex or
  edge it lies on, so the pseudonormal does not depend on which triangle answered;
* on a non-convex mesh ``point`` lies on S_rho whenever x is outside S_rho
  (``distance >= 0``); from nearer, p + rho n̂ can come closer than rho to another part of
  the object (a concavity narrower than the fingertip), where no fingertip centre fits;
* curvature depends on the mesh feature (face, edge or vertex) whose interior holds p.
  S_rho over a face is a plane (K = 0), over a convex edge a cylinder of radius rho about
  the edge (1/rho across it, 0 along it: K = (1/rho)(I₂ − ẽẽᵀ) with ẽ the edge direction in
  (t₁, t₂)), over a convex vertex a sphere of radius rho (K = I/rho). The normal n̂ is
  continuous on S_rho even though the mesh is faceted.

Concave (reflex) features. Seen from outside, a reflex edge is never the unique closest
feature: the points closest to it are the ties between its two faces, where S_rho has a
concave crease and no curvature. We report K = 0 there (the one-sided curvature of both
planar sheets meeting at the crease). The same holds for a vertex whose outer normal cone
{d : d·(w − v) ≤ 0 for every neighbour w} has an empty interior (saddle or dented
vertices): K = 0. A vertex with a reflex incident edge whose normal cone still has an
interior (tested with its pseudonormal) keeps K = I/rho: S_rho there really is a sphere.
Flat edges and vertices (coplanar faces, like a box face's diagonal or a cylinder cap's
centre) give K = 0; a vertex in the middle of a straight convex crease gives the crease's
cylinder. A feature counts as flat below 1e-6 rad between normals
(:data:`~graspqp.surfaces.offset_tables.FLAT_ANGLE`; the tables are built in
:mod:`graspqp.surfaces.offset_tables`).

Inside/outside. python-fcl returns *unsigned* distances (inside points get a positive
distance to the nearest triangle). The sign is taken from the angle-weighted pseudonormal
of the closest feature (Bærentzen and Aanæs, IEEE TVCG 2005): x is inside iff
(x − p)·ñ < 0. That is exact for a closed, consistently outward-wound mesh; for an open
mesh "inside" means "behind the nearest face" (a warning says so at construction).

How queries are answered (speed matters: every control step queries every contact):

1. Warm start (convex meshes only, when ``hint`` holds the triangle of the previous query):
   a Voronoi walk. Take the closest point p of the hinted triangle and test whether
   x − p lies in the normal cone of the feature holding p (face: d·n̂_f ≥ 0; edge: d·u_g ≤ 0
   with u_g the in-plane direction into the face g across the edge; vertex: d·(w − v) ≤ 0
   for every neighbour w). For a convex polytope that is an exact certificate that p is the
   global closest point. If a test fails, the failing direction points into a neighbouring
   triangle whose closest point is strictly nearer; move there and repeat (at most
   ``max_walk`` moves). Distance strictly decreases, so the walk cannot cycle.
2. Otherwise (cold queries, non-convex meshes, inside points, walks that ran out): FCL's
   BVH distance to a zero-radius sphere gives the closest triangle (a fresh
   ``DistanceResult`` per call: a reused one keeps stale witness points). Its answer is
   re-checked against our own exact point-triangle distance.

For a non-convex mesh there is no cheap certificate at fingertip-sized distances (another
part of the object may be nearer than the local minimum the walk finds), so the hint is
not used and every query goes through the BVH; warm and cold answers are the same.

Each point is handled by plain-Python float arithmetic: the control loop queries 2-3
points per step, where numpy's per-call overhead (about 1 µs per operation, tens of
operations) would cost several times the geometry itself. Measured in
``benchmarks/perf_offset.py``.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._linalg import cross, dot, norm
from .._validate import MAX_SAMPLES, as_count, as_positive, as_rng
from ..errors import GraspQPWarning, InvalidInputError, MeshError
from ..geometry.triangles import FACE_REGION, closest_on_triangle
from .base import Surface, SurfacePoint
from .offset_point import ANSWER_WIDTH, offset_answer, snapped_feature, surface_points
from .offset_tables import OffsetTables, build_offset_tables
from .table_cache import MeshFacts, mesh_key, read_tables, write_tables

__all__ = ["OffsetSurface"]

# What a closest-triangle search returns: face, its table row, closest point, region, and
# the number of walk moves it took.
_Found = tuple[int, list[float], float, float, float, int, int]


def _tables_and_facts(mesh: Any, vertices: NDArray[np.float64], faces: NDArray[np.int64],
                      name: str | None) -> tuple[OffsetTables, MeshFacts]:
    """The mesh's offset tables and trimesh facts: from the disk cache (:mod:`~graspqp.surfaces.table_cache`), or built and stored."""
    key = mesh_key(vertices, faces, "tables")
    cached = read_tables(key, vertices, faces)
    if cached is not None:
        return cached
    is_watertight, is_convex = bool(mesh.is_watertight), bool(mesh.is_convex)
    tables = build_offset_tables(vertices, faces, is_convex, name)
    facts = MeshFacts(is_convex, is_watertight, float(mesh.volume) if is_watertight else 0.0)
    write_tables(key, tables, facts, faces)
    return tables, facts


class OffsetSurface(Surface):
    """The offset surface S_rho of a triangle mesh, rho = ``radius`` (the fingertip radius).

    Args:
        mesh: a ``trimesh.Trimesh`` in metres with outward winding (use
            :func:`graspqp.repair_mesh` on scans first).
        radius: fingertip radius rho > 0, in metres.
        max_walk: the most triangle-to-triangle moves a warm-started query makes before it
            falls back to the BVH (convex meshes only).

    Attributes:
        mesh: the mesh (not copied: do not modify it afterwards).
        fingertip_radius: rho.
        is_convex: ``mesh.is_convex``; warm starts are used only when it is True.
        is_watertight: whether inside/outside (the sign of ``distance``) is well defined.
        stats: counters since construction: ``queries`` (points), ``warm`` (points
            answered by the warm-start walk), ``walk_moves`` and ``bvh`` (points sent to
            FCL), ``fallback`` (FCL answers that failed our re-check and were recomputed),
            ``compiled`` (points answered by the compiled search alone, :meth:`prefer_compiled`).

    Raises:
        InvalidInputError: ``radius`` is not a finite number > 0, or ``mesh`` is not a
            ``trimesh.Trimesh``.
        MeshError: the mesh is empty, has non-finite vertices or zero-area faces, or is
            closed but wound inside out.

    Not thread-safe: queries reuse one FCL query object.
    """

    def __init__(self, mesh: Any, radius: float, *, max_walk: int = 16) -> None:
        import trimesh

        if isinstance(mesh, trimesh.Scene):
            raise MeshError(
                "OffsetSurface needs one trimesh.Trimesh, got a trimesh.Scene; "
                "load it with graspqp.load_mesh, which concatenates the scene",
                None,
            )
        if not isinstance(mesh, trimesh.Trimesh):
            raise InvalidInputError(
                f"mesh must be a trimesh.Trimesh, got {type(mesh).__name__}; for a file or a "
                "spec string use graspqp.load_surface",
                "mesh",
            )
        self.fingertip_radius = as_positive(radius, "radius")
        if int(max_walk) != max_walk or max_walk < 0:
            raise InvalidInputError(f"max_walk must be a non-negative integer, got {max_walk!r}", "max_walk")
        self.max_walk = int(max_walk)
        vertices = np.array(mesh.vertices, dtype=np.float64)
        faces = np.array(mesh.faces, dtype=np.int64).reshape(-1, 3)
        name = mesh.metadata.get("file_name") if isinstance(mesh.metadata, dict) else None
        if faces.shape[0] == 0 or vertices.shape[0] < 3:
            raise MeshError("the mesh is empty (no triangles); check the file or the mesh you built", name)
        if not np.all(np.isfinite(vertices)):
            raise MeshError("the mesh has NaN or infinite vertex coordinates", name)
        if faces.min() < 0 or faces.max() >= vertices.shape[0]:
            raise MeshError("the mesh's faces refer to vertices that do not exist", name)
        self.mesh = mesh
        tables, facts = _tables_and_facts(mesh, vertices, faces, name)
        self.is_watertight, self.is_convex = facts.is_watertight, facts.is_convex
        self._scale = tables.scale
        self._face_table, self._feature_table = tables.face_table, tables.feature_table
        self._vertex_dirs, self._vertex_faces = tables.vertex_dirs, tables.vertex_faces
        self.reflex_edge_count = tables.reflex_edge_count
        if self.is_watertight and facts.volume < 0.0:
            raise MeshError(
                "the mesh is closed but wound inside out (negative volume), so its normals point "
                "inwards; fix it with graspqp.repair_mesh(mesh)",
                name,
            )
        if not self.is_watertight:
            warnings.warn(
                "OffsetSurface of a mesh that is not watertight: inside/outside (the sign of "
                "distance) only means 'behind / in front of the nearest face'; "
                "graspqp.repair_mesh can often close it",
                GraspQPWarning,
                stacklevel=2,
            )
        self._build_bvh(vertices, faces)
        self._tree: Any = None  # the compiled search's tree and kernel (prefer_compiled)
        self._kernel: Any = None
        self.stats = {"queries": 0, "warm": 0, "walk_moves": 0, "bvh": 0, "fallback": 0, "compiled": 0}

    # ------------------------------------------------------------------ set-up

    def _build_bvh(self, vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> None:
        import fcl

        self._fcl = fcl
        model = fcl.BVHModel()
        model.beginModel(vertices.shape[0], faces.shape[0])
        model.addSubModel(vertices, faces)
        model.endModel()
        self._bvh_object = fcl.CollisionObject(model, fcl.Transform())
        self._probe = fcl.CollisionObject(fcl.Sphere(0.0), fcl.Transform())
        self._request = fcl.DistanceRequest()

    def __reduce__(self) -> tuple[Any, ...]:
        # FCL objects do not pickle; rebuild from the mesh.
        return (type(self), (self.mesh, self.fingertip_radius), {"max_walk": self.max_walk})

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.max_walk = state["max_walk"]

    # ------------------------------------------------------------------ queries

    def _walk(self, x: float, y: float, z: float, face: int) -> _Found | None:
        """Warm-start Voronoi walk from ``face`` (convex meshes). None when it gives up."""
        face_table = self._face_table
        vertex_dirs, vertex_faces = self._vertex_dirs, self._vertex_faces
        for moves in range(self.max_walk + 1):
            row = face_table[face].tolist()
            px, py, pz, region = closest_on_triangle(x, y, z, row)
            dx, dy, dz = x - px, y - py, z - pz
            if region == FACE_REGION:
                if dx * row[12] + dy * row[13] + dz * row[14] >= 0.0:
                    return face, row, px, py, pz, region, moves
                return None  # inside: the BVH decides
            if region <= 3:
                k = region - 1
                neighbour = int(row[30 + k])
                if neighbour < 0:
                    return None
                ux, uy, uz = row[15 + 3 * k : 18 + 3 * k]
                if dx * ux + dy * uy + dz * uz <= 0.0:
                    return face, row, px, py, pz, region, moves
                face = neighbour
                continue
            if vertex_dirs is None or vertex_faces is None:
                return None
            vertex = int(row[29 + region])
            dirs = vertex_dirs[vertex].tolist()
            best, best_slot = 0.0, -1
            for slot in range(0, len(dirs), 3):
                along = dx * dirs[slot] + dy * dirs[slot + 1] + dz * dirs[slot + 2]
                if along > best:
                    best, best_slot = along, slot
            if best_slot < 0:
                return face, row, px, py, pz, region, moves
            face = int(vertex_faces[vertex, best_slot // 3])
        return None

    def _bvh_closest(self, x: float, y: float, z: float, point: NDArray[np.float64]) -> _Found:
        """Closest triangle by FCL's BVH, re-checked with our own point-triangle distance."""
        fcl = self._fcl
        self._probe.setTranslation(point)
        result = fcl.DistanceResult()  # fresh each call: a reused result keeps stale witnesses
        reported = fcl.distance(self._bvh_object, self._probe, self._request, result)
        face = int(result.b1)
        face_count = self._face_table.shape[0]
        if 0 <= face < face_count:
            row = self._face_table[face].tolist()
            px, py, pz, region = closest_on_triangle(x, y, z, row)
            found = math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2)
            if abs(found - max(reported, 0.0)) <= 1e-9 * self._scale:
                return face, row, px, py, pz, region, 0
        self.stats["fallback"] += 1
        return self._exhaustive_closest(x, y, z)

    def _exhaustive_closest(self, x: float, y: float, z: float) -> _Found:
        """Closest triangle over a candidate set that provably holds it (slow, rare)."""
        vertices = self._face_table[:, 0:3]
        # Every triangle within the nearest vertex's distance is a candidate: test all
        # triangles whose bounding sphere about the first vertex reaches that far.
        query = np.array([x, y, z])
        reach = np.sqrt(np.max(np.stack([
            dot(self._face_table[:, 3:6], self._face_table[:, 3:6]),
            dot(self._face_table[:, 6:9], self._face_table[:, 6:9]),
        ]), axis=0))
        corner_gap = norm(vertices - query)
        bound = float(np.min(corner_gap))
        candidates = np.flatnonzero(corner_gap - reach <= bound + 1e-12 * self._scale)
        best: _Found | None = None
        best_distance = math.inf
        for face in candidates.tolist():
            row = self._face_table[face].tolist()
            px, py, pz, region = closest_on_triangle(x, y, z, row)
            gap = (x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2
            if gap < best_distance:
                best_distance, best = gap, (face, row, px, py, pz, region, 0)
        assert best is not None  # the nearest vertex's own triangles are always candidates
        return best

    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        face_count = self._face_table.shape[0]
        use_hint = hint is not None and self.is_convex
        if self._kernel is not None and not use_hint:
            return self._compiled_query(points)
        hints = hint.tolist() if use_hint and hint is not None else None
        stats = self.stats
        rows: list[tuple[float, ...]] = []
        for i, (x, y, z) in enumerate(points.tolist()):
            found = None
            if hints is not None and 0 <= hints[i] < face_count:
                found = self._walk(x, y, z, hints[i])
            if found is not None:
                stats["warm"] += 1
                stats["walk_moves"] += found[6]
            else:
                stats["bvh"] += 1
                found = self._bvh_closest(x, y, z, points[i])
            rows.append(self._answer(x, y, z, found))
        stats["queries"] += len(rows)
        return surface_points(np.array(rows))

    def _answer(self, x: float, y: float, z: float, found: _Found) -> tuple[float, ...]:
        """One point's answer row from its closest triangle (:mod:`~graspqp.surfaces.offset_point`)."""
        rho, on_surface = self.fingertip_radius, 1e-12 * self._scale
        face, row, px, py, pz, region, _ = found
        feature, gap = snapped_feature(x, y, z, face, row, px, py, pz, region, on_surface)
        return offset_answer(x, y, z, face, px, py, pz, gap, self._feature_table[feature].tolist(), rho, 1.0 / rho,
                             on_surface)

    def _compiled_query(self, points: NDArray[np.float64]) -> SurfacePoint:
        """Every point through the compiled tree search (:mod:`~graspqp.surfaces.mesh_bvh`)."""
        tree = self._tree
        assert tree is not None and self._kernel is not None  # set together by prefer_compiled
        table = np.empty((points.shape[0], ANSWER_WIDTH))
        tied = np.empty(points.shape[0], dtype=np.bool_)
        self._kernel(points, self._face_table, self._feature_table, tree.lower, tree.upper, tree.leaf_faces,
                     tree.slots, tree.first_leaf, self.fingertip_radius, 1e-12 * self._scale, table, tied)
        ties = np.flatnonzero(tied).tolist()
        for i in ties:  # several nearest triangles: FCL names one, as on the Python path
            x, y, z = points[i].tolist()
            table[i] = self._answer(x, y, z, self._bvh_closest(x, y, z, points[i]))
        stats = self.stats
        stats["queries"] += points.shape[0]
        stats["bvh"] += len(ties)
        stats["compiled"] += points.shape[0] - len(ties)
        return surface_points(table)

    def prefer_compiled(self) -> bool:
        """Answer queries with the compiled tree search from now on, when numba is in use.

        The first call builds the tree (a few ms for 16k faces) and loads the kernel (numba's
        import, ~0.4 s, unless a kernel already paid it): worth it for a refinement of many
        steps, not for a one-off query, so callers opt in (the hand steppers do). Queries
        on a convex mesh keep the Voronoi walk (the search serves non-convex meshes only, where
        the walk is not used and the face id an answer names is never read back). Returns whether the
        compiled search is in use; without numba, or with ``GRASPQP_NO_JIT`` set, the FCL
        path stays. The answers are the FCL path's, bit for bit (points with several nearest
        triangles are still sent to FCL, which picks among them: :mod:`~graspqp.surfaces.mesh_bvh`).
        """
        if self._kernel is None and not self.is_convex:  # convex meshes: the warm-start walk
            from .mesh_bvh import build_mesh_tree, compiled_offset_query

            kernel = compiled_offset_query()
            if kernel is not None:
                self._tree = build_mesh_tree(self._face_table)
                self._kernel = kernel
        return self._kernel is not None

    # ------------------------------------------------------------------ geometry

    def touching(self, point: Any, tolerance: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Every mesh triangle within ρ + ``tolerance`` of ``point`` (:func:`~graspqp.surfaces.creases.offset_touching`)."""
        from .creases import offset_touching

        found = offset_touching(self, point, tolerance)
        return super().touching(point, tolerance) if found is None else found

    @property
    def centroid(self) -> NDArray[np.float64]:
        """Volume centroid for a closed mesh; area centroid of the triangles otherwise."""
        if self.is_watertight:
            return np.array(self.mesh.center_mass, dtype=np.float64)
        return np.array(self.mesh.centroid, dtype=np.float64)

    @property
    def characteristic_length(self) -> float:
        """Largest distance from the centroid to a mesh vertex, in metres."""
        return float(np.max(norm(np.asarray(self.mesh.vertices) - self.centroid)))

    @property
    def bounds(self) -> NDArray[np.float64]:
        """Mesh bounds grown by rho: exactly the axis-aligned bounds of S_rho."""
        bounds = np.array(self.mesh.bounds, dtype=np.float64)
        return bounds + np.array([[-1.0], [1.0]]) * self.fingertip_radius

    def sample(self, count: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        """(count, 3) points on S_rho, uniform by area over the parts of S_rho above faces.

        A point p drawn uniformly on the mesh's triangles is lifted to p + rho n̂_f. On a
        convex mesh that always lies on S_rho; on a non-convex one another part of the
        object may be nearer than rho (inside a mug's handle, say): such points are
        rejected and redrawn, so every returned point satisfies |query(x).distance| ≈ 0.
        The cylindrical and spherical strips over edges and vertices are not sampled.
        """
        count = as_count(count, "count", low=0, high=MAX_SAMPLES)
        generator = as_rng(rng)
        table = self._face_table
        areas = norm(cross(table[:, 3:6], table[:, 6:9]))
        probability = areas / areas.sum()
        kept: list[NDArray[np.float64]] = []
        total = 0
        tolerance = 1e-9 * self._scale
        for _ in range(1000):
            if total >= count:
                break
            batch = max(count - total, 1) + 8
            face = generator.choice(table.shape[0], size=batch, p=probability)
            u, v = generator.random(batch), generator.random(batch)
            flip = u + v > 1.0
            u, v = np.where(flip, 1.0 - u, u), np.where(flip, 1.0 - v, v)
            surface = table[face, 0:3] + u[:, None] * table[face, 3:6] + v[:, None] * table[face, 6:9]
            lifted = surface + self.fingertip_radius * table[face, 12:15]
            if not self.is_convex:
                lifted = lifted[np.abs(self.query(lifted).distance) <= tolerance]
            kept.append(lifted)
            total += lifted.shape[0]
        else:  # pragma: no cover - needs a mesh with almost no free face area
            raise MeshError("could not sample points on the offset surface: rho is larger than the object's free faces allow")
        return np.concatenate(kept)[:count] if kept else np.zeros((0, 3))

    def to_mesh(self):
        """The underlying mesh (not a copy)."""
        return self.mesh

    def describe(self) -> str:
        return (
            f"OffsetSurface(faces={self._face_table.shape[0]}, rho={self.fingertip_radius:g}, "
            f"convex={self.is_convex}, watertight={self.is_watertight})"
        )

