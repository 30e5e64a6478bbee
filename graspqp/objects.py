"""Objects to grasp: mesh files, their repair, analytic spec strings, and the bundled meshes.

* :func:`load_mesh` reads STL, OBJ, PLY or GLB (a scene is concatenated into one mesh).
* :func:`repair_mesh` makes a scan usable: it drops degenerate and duplicate triangles,
  merges coincident vertices, fills small holes, and makes the winding consistent and
  outward. A mesh that was not watertight and could be closed is returned with a
  :class:`~graspqp.errors.GraspQPWarning` saying what was done; one that cannot be closed is
  refused with a :class:`~graspqp.errors.MeshError` giving the reason.
* :func:`parse_spec` turns ``"sphere:R"``, ``"ellipsoid:a,b,c"``, ``"box:x,y,z"`` or
  ``"cylinder:R,H"`` (metres) into an analytic surface.
* :func:`load_surface` accepts any of: a Surface, a trimesh, a spec, a bundled mesh name
  (``"towel_roll"``) or a mesh path, and returns the surface a fingertip centre moves on.
* :func:`bundled_meshes` names the meshes shipped in the repository's ``meshes/``.
"""

from __future__ import annotations

import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import GraspQPWarning, InvalidInputError, MeshError, UnknownNameError
from .surfaces.analytic import Box, Cylinder, Ellipsoid, Sphere
from .surfaces.base import Surface
from .surfaces.offset import OffsetSurface

__all__ = [
    "MESH_FORMATS",
    "RepairReport",
    "SPEC_KINDS",
    "bundled_meshes",
    "load_mesh",
    "load_surface",
    "parse_spec",
    "repair_mesh",
]

#: File extensions :func:`load_mesh` reads (the first four are tested).
MESH_FORMATS = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off")

#: Analytic spec kinds and what their numbers mean (all in metres).
SPEC_KINDS = {
    "sphere": ("R", "radius"),
    "ellipsoid": ("a,b,c", "semi-axes"),
    "box": ("x,y,z", "full side lengths"),
    "cylinder": ("R,H", "radius and height, axis z"),
}

# A mesh larger than this (metres) is probably in millimetres.
_SUSPICIOUSLY_LARGE = 5.0

_MESH_DIR = Path(__file__).resolve().parent.parent / "meshes"


# ---------------------------------------------------------------------- loading


def load_mesh(path: str | os.PathLike[str]) -> Any:
    """Read a triangle mesh file (STL, OBJ, PLY, GLB) as one ``trimesh.Trimesh``.

    A file holding a scene (GLB, multi-object OBJ) is flattened: every mesh instance is
    transformed into the scene frame and concatenated. Units are not converted: graspqp
    works in metres, and a mesh more than 5 m across triggers a
    :class:`~graspqp.errors.GraspQPWarning` (it is probably in millimetres).

    Raises:
        MeshError: the file is missing, has an unsupported extension, cannot be parsed,
            holds no triangles, or has non-finite vertices. ``error.path`` is the path.
    """
    import trimesh

    file = Path(path)
    where = str(file)
    if not file.exists():
        names = ", ".join(sorted(bundled_meshes())) or "none found"
        raise MeshError(
            f"mesh file not found: {where}; check the path (bundled meshes: {names}; analytic specs: "
            + ", ".join(f"{kind}:{numbers}" for kind, (numbers, _) in SPEC_KINDS.items())
            + ")",
            where,
        )
    if file.is_dir():
        raise MeshError(f"{where} is a directory, not a mesh file", where)
    suffix = file.suffix.lower()
    if suffix not in MESH_FORMATS:
        raise MeshError(
            f"unsupported mesh format {suffix or '(no extension)'!r} for {where}; "
            f"use one of {', '.join(MESH_FORMATS)}",
            where,
        )
    try:
        loaded = trimesh.load(where, force=None)
    except Exception as error:  # trimesh raises many types on bad files
        raise MeshError(
            f"could not parse {where} as a {suffix[1:].upper()} mesh ({type(error).__name__}: {error}); "
            "check that the file is complete and really in that format",
            where,
        ) from None
    if isinstance(loaded, trimesh.Scene):
        meshes = [geometry for geometry in loaded.dump() if isinstance(geometry, trimesh.Trimesh)]
        loaded = trimesh.util.concatenate(meshes) if meshes else None
    if not isinstance(loaded, trimesh.Trimesh):
        kind = "nothing" if loaded is None else type(loaded).__name__
        raise MeshError(f"{where} holds {kind}, not a triangle mesh", where)
    if len(loaded.faces) == 0:
        raise MeshError(f"{where} holds an empty mesh (no triangles); re-export it with its geometry", where)
    if not np.all(np.isfinite(loaded.vertices)):
        raise MeshError(f"{where} has NaN or infinite vertex coordinates; re-export it", where)
    loaded.metadata["file_name"] = where
    extent = float(np.max(loaded.extents))
    if extent > _SUSPICIOUSLY_LARGE:
        warnings.warn(
            f"{where} is {extent:g} m across; graspqp works in metres: if the file is in "
            "millimetres, scale it with mesh.apply_scale(0.001)",
            GraspQPWarning,
            stacklevel=2,
        )
    return loaded


# ---------------------------------------------------------------------- repair


@dataclass
class RepairReport:
    """What :func:`repair_mesh` found and did. ``actions`` lists the changes in words."""

    source: str | None
    faces_before: int
    faces_after: int = 0
    merged_vertices: int = 0
    nonfinite_faces: int = 0
    degenerate_faces: int = 0
    duplicate_faces: int = 0
    holes_filled: int = 0
    hole_faces_added: int = 0
    flipped_faces: int = 0
    inverted_bodies: int = 0
    open_edges_before: int = 0
    open_edges_after: int = 0
    nonmanifold_edges_before: int = 0
    nonmanifold_edges_after: int = 0
    unfilled_holes: list[int] = field(default_factory=list)
    watertight_before: bool = False
    watertight: bool = False
    is_volume: bool = False
    actions: list[str] = field(default_factory=list)

    @property
    def changed(self) -> bool:
        """Whether the repair changed the geometry or orientation of any triangle."""
        return bool(self.actions)

    def __str__(self) -> str:
        state = "watertight" if self.watertight else f"NOT watertight ({self.open_edges_after} open edges)"
        done = "; ".join(self.actions) if self.actions else "nothing to repair"
        return f"{self.source or 'mesh'}: {done}; {self.faces_before} -> {self.faces_after} faces, {state}"


def _edge_use(faces: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Directed edges (3F, 2) in face order, the unique edge of each, and each edge's use count."""
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)
    if directed.shape[0] == 0:
        return directed, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    size = int(directed.max()) + 1
    low, high = np.minimum(directed[:, 0], directed[:, 1]), np.maximum(directed[:, 0], directed[:, 1])
    _, inverse, counts = np.unique(low * size + high, return_inverse=True, return_counts=True)
    return directed, inverse.reshape(-1), counts


def _drop_duplicate_faces(faces: NDArray[np.int64]) -> tuple[NDArray[np.int64], int]:
    """Drop repeated triangles. Same orientation: keep one copy. A pair wound oppositely is a
    zero-thickness fin (two sides of one membrane, as in some YCB scans): drop both."""
    if faces.shape[0] == 0:
        return faces, 0
    key = np.sort(faces, axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    keep = np.ones(faces.shape[0], dtype=bool)
    for group in np.flatnonzero(counts > 1).tolist():
        members = np.flatnonzero(inverse == group)
        # Orientation = parity of the rotation that sorts the triangle.
        rolled = [tuple(np.roll(faces[m], -int(np.argmin(faces[m]))).tolist()) for m in members]
        forward = [m for m, r in zip(members.tolist(), rolled) if r[1] < r[2]]
        backward = [m for m, r in zip(members.tolist(), rolled) if r[1] > r[2]]
        pairs = min(len(forward), len(backward))
        drop = forward[:pairs] + backward[:pairs]
        rest = forward[pairs:] + backward[pairs:]
        drop += rest[1:]  # of the unpaired copies (all one orientation) keep one
        keep[drop] = False
    return faces[keep], int((~keep).sum())


def _degenerate(vertices: NDArray[np.float64], faces: NDArray[np.int64], scale: float) -> NDArray[np.bool_]:
    """Triangles with a repeated vertex or (almost) zero area: the ones OffsetSurface refuses."""
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    double_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    return repeated | (double_area <= 1e-12 * scale * scale)


def _simple_cycles(loop: list[int]) -> list[list[int]]:
    """Split a closed vertex loop that passes through some vertex twice into simple loops."""
    cycles: list[list[int]] = []
    stack: list[int] = []
    position: dict[int, int] = {}
    for vertex in loop + [loop[0]]:
        if vertex in position:
            start = position[vertex]
            cycle = stack[start:]
            for gone in cycle:
                del position[gone]
            del stack[start:]
            if len(cycle) >= 3:
                cycles.append(cycle)
        position[vertex] = len(stack)
        stack.append(vertex)
    return cycles


def _fill_small_holes(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_edges: int
) -> tuple[NDArray[np.float64], NDArray[np.int64], int, int, list[int]]:
    """Close boundary loops of at most ``max_edges`` edges with a fan about their centroid.

    A boundary edge u -> v (its one face runs u -> v) gets the new triangle (v, u, c), which
    is wound consistently with that face. Returns the new arrays, the holes filled, the
    triangles added, and the sizes of the loops left open.
    """
    directed, edge_of_slot, counts = _edge_use(faces)
    boundary = directed[counts[edge_of_slot] == 1]
    if boundary.shape[0] == 0:
        return vertices, faces, 0, 0, []
    outgoing: dict[int, list[int]] = {}
    for u, v in boundary.tolist():
        outgoing.setdefault(u, []).append(v)
    scale = float(np.max(np.ptp(vertices, axis=0)))
    new_vertices = [vertices]
    new_faces = [faces]
    next_vertex = vertices.shape[0]
    filled = added = 0
    unfilled: list[int] = []
    loops: list[list[int]] = []
    # Trace loops edge by edge (a boundary may touch itself at a vertex: each pass through
    # such a vertex takes a still-unused outgoing edge); a loop closes at its start vertex.
    for start in list(outgoing):
        while outgoing.get(start):
            loop = [start]
            closed = False
            while len(loop) <= 4 * boundary.shape[0]:
                options = outgoing.get(loop[-1])
                if not options:
                    break
                following = options.pop()
                if following == start:
                    closed = True
                    break
                loop.append(following)
            if not closed:
                unfilled.append(len(loop))
                continue
            loops.extend(_simple_cycles(loop))
    for loop in loops:
        if len(loop) > max_edges:
            unfilled.append(len(loop))
            continue
        if len(loop) == 3:
            patch_vertices = vertices[:0]
            triangles = [[loop[2], loop[1], loop[0]]]
        else:
            patch_vertices = vertices[loop].mean(axis=0, keepdims=True)
            centre = next_vertex
            triangles = [[loop[(i + 1) % len(loop)], loop[i], centre] for i in range(len(loop))]
        patch = np.array(triangles, dtype=np.int64)
        corners = np.concatenate(new_vertices + [patch_vertices])
        if np.any(_degenerate(corners, patch, scale)):
            unfilled.append(len(loop))  # a sliver hole (collinear boundary): no valid fan
            continue
        new_vertices.append(patch_vertices)
        next_vertex += patch_vertices.shape[0]
        new_faces.append(patch)
        filled += 1
        added += len(triangles)
    return np.concatenate(new_vertices), np.concatenate(new_faces), filled, added, unfilled


def _fix_winding(faces: NDArray[np.int64]) -> tuple[NDArray[np.int64], int]:
    """Flip triangles so that every manifold edge is used once in each direction.

    Breadth-first over the face adjacency (scipy), each face takes the orientation that agrees
    with the face it was reached from. Returns the faces and the number flipped.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    face_count = faces.shape[0]
    directed, edge_of_slot, counts = _edge_use(faces)
    order = np.argsort(edge_of_slot, kind="stable")
    first = np.zeros(counts.shape[0], dtype=np.int64)
    np.cumsum(counts[:-1], out=first[1:])
    manifold = counts == 2
    s0, s1 = order[first[manifold]], order[first[manifold] + 1]
    f0, f1 = s0 // 3, s1 // 3
    # Consistent neighbours run the shared edge in opposite directions.
    agree = directed[s0, 0] == directed[s1, 1]
    if np.all(agree):
        return faces, 0
    weight = np.where(agree, 1, 2)  # stored +1 so that "agree" is not an implicit zero
    graph = coo_matrix((np.concatenate([weight, weight]), (np.concatenate([f0, f1]), np.concatenate([f1, f0]))),
                       shape=(face_count, face_count)).tocsr()  # fmt: skip
    component_count, labels = connected_components(graph, directed=False)
    pair_key = np.minimum(f0, f1) * face_count + np.maximum(f0, f1)
    key_order = np.argsort(pair_key)
    flip = np.zeros(face_count, dtype=bool)
    for component in range(component_count):
        root = int(np.flatnonzero(labels == component)[0])
        visit, predecessor = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        children = visit[1:]
        parents = predecessor[children]
        wanted = np.minimum(children, parents) * face_count + np.maximum(children, parents)
        found = key_order[np.searchsorted(pair_key, wanted, sorter=key_order)]
        disagree = (~agree[found]).tolist()
        for child, parent, differs in zip(children.tolist(), parents.tolist(), disagree):
            flip[child] = flip[parent] ^ differs
    fixed = faces.copy()
    fixed[flip] = fixed[flip][:, ::-1]
    return fixed, int(flip.sum())


def _fix_inversion(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> tuple[NDArray[np.int64], int]:
    """Reverse every closed connected body whose signed volume is negative (inside out)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    face_count = faces.shape[0]
    directed, edge_of_slot, counts = _edge_use(faces)
    slot_face = np.repeat(np.arange(face_count), 3)
    graph = coo_matrix((np.ones(3 * face_count), (slot_face, edge_of_slot)),
                       shape=(face_count, counts.shape[0])).tocsr()  # fmt: skip
    # Faces sharing an edge are connected: components of the face-edge bipartite graph.
    component_count, labels = connected_components(graph @ graph.T, directed=False)
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    signed = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    volume = np.bincount(labels, weights=signed, minlength=component_count)
    open_slot = counts[edge_of_slot] != 2
    open_component = np.zeros(component_count, dtype=bool)
    open_component[labels[slot_face[open_slot]]] = True
    inverted = (volume < 0.0) & ~open_component
    fixed = faces.copy()
    flip = inverted[labels]
    fixed[flip] = fixed[flip][:, ::-1]
    return fixed, int(inverted.sum())


def repair_mesh(
    mesh: Any, *, max_hole_edges: int = 32, require_watertight: bool = True
) -> tuple[Any, RepairReport]:
    """A cleaned copy of ``mesh`` and a :class:`RepairReport` of what was done.

    In order: drop triangles with non-finite vertices; merge coincident vertices; drop
    degenerate (zero-area or repeated-vertex) triangles; drop duplicate triangles (a pair
    wound oppositely is a zero-thickness fin: both go); drop unused vertices; fill holes
    whose boundary loop has at most ``max_hole_edges`` edges (fan about the loop's centroid);
    make the winding consistent; turn inside-out closed bodies the right way out.

    If the input was not watertight (or not a consistently wound volume) and the result is,
    a :class:`~graspqp.errors.GraspQPWarning` says what was done. If the result is still not
    watertight, :class:`~graspqp.errors.MeshError` names the open edges and holes (unless
    ``require_watertight=False``, which returns it with a warning).

    Raises:
        InvalidInputError: ``mesh`` is not a ``trimesh.Trimesh``.
        MeshError: the mesh is empty, or nothing is left after cleaning, or it cannot be
            made watertight (with ``require_watertight``).
    """
    import trimesh

    if not isinstance(mesh, trimesh.Trimesh):
        raise InvalidInputError(f"repair_mesh needs a trimesh.Trimesh, got {type(mesh).__name__}", "mesh")
    source = mesh.metadata.get("file_name") if isinstance(mesh.metadata, dict) else None
    where = source or "the mesh"
    vertices = np.array(mesh.vertices, dtype=np.float64)
    faces = np.array(mesh.faces, dtype=np.int64).reshape(-1, 3)
    report = RepairReport(source=source, faces_before=int(faces.shape[0]))
    if faces.shape[0] == 0:
        raise MeshError(f"{where} is empty (no triangles); nothing to repair", source)
    _, slots, counts = _edge_use(faces)
    report.open_edges_before = int(np.sum(counts == 1))
    report.nonmanifold_edges_before = int(np.sum(counts > 2))
    report.watertight_before = bool(mesh.is_watertight)
    was_volume = bool(mesh.is_volume)

    finite = np.all(np.isfinite(vertices), axis=1)
    good = finite[faces].all(axis=1)
    report.nonfinite_faces = int((~good).sum())
    faces = faces[good]
    if report.nonfinite_faces:
        report.actions.append(f"dropped {report.nonfinite_faces} triangles with NaN/inf vertices")

    work = trimesh.Trimesh(vertices=np.where(finite[:, None], vertices, 0.0), faces=faces, process=False)
    work.remove_unreferenced_vertices()
    before = len(work.vertices)
    work.merge_vertices()
    report.merged_vertices = before - len(work.vertices)
    if report.merged_vertices:
        report.actions.append(f"merged {report.merged_vertices} coincident vertices")
    vertices = np.array(work.vertices, dtype=np.float64)
    faces = np.array(work.faces, dtype=np.int64).reshape(-1, 3)

    scale = float(np.max(np.ptp(vertices, axis=0))) if vertices.shape[0] else 0.0
    nondegenerate = ~_degenerate(vertices, faces, scale)
    report.degenerate_faces = int((~nondegenerate).sum())
    faces = faces[nondegenerate]
    if report.degenerate_faces:
        report.actions.append(f"dropped {report.degenerate_faces} degenerate (zero-area) triangles")

    faces, report.duplicate_faces = _drop_duplicate_faces(faces)
    if report.duplicate_faces:
        report.actions.append(f"dropped {report.duplicate_faces} duplicate triangles")
    if faces.shape[0] == 0:
        raise MeshError(f"nothing is left of {where} after dropping degenerate and duplicate triangles", source)

    vertices, faces, report.holes_filled, report.hole_faces_added, report.unfilled_holes = _fill_small_holes(
        vertices, faces, max_hole_edges
    )
    if report.holes_filled:
        report.actions.append(
            f"filled {report.holes_filled} holes of <= {max_hole_edges} edges with {report.hole_faces_added} triangles"
        )
    oriented, _ = _fix_winding(faces)
    oriented, report.inverted_bodies = _fix_inversion(vertices, oriented)
    report.flipped_faces = int(np.sum(np.any(oriented != faces, axis=1)))
    faces = oriented
    if report.flipped_faces:
        report.actions.append(
            f"reversed {report.flipped_faces} triangles to make the winding consistent and outward"
        )

    repaired = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    repaired.remove_unreferenced_vertices()
    if source:
        repaired.metadata["file_name"] = source
    _, slots, counts = _edge_use(np.asarray(repaired.faces, dtype=np.int64))
    report.faces_after = len(repaired.faces)
    report.open_edges_after = int(np.sum(counts == 1))
    report.nonmanifold_edges_after = int(np.sum(counts > 2))
    report.watertight = bool(repaired.is_watertight)
    report.is_volume = bool(repaired.is_volume)

    if not report.watertight:
        reason = (
            f"{where} is not watertight: {report.open_edges_after} open edges"
            + (f" in holes of {sorted(report.unfilled_holes, reverse=True)[:5]} edges" if report.unfilled_holes else "")
            + (f", {report.nonmanifold_edges_after} edges shared by more than two triangles" if report.nonmanifold_edges_after else "")
            + f" (holes larger than {max_hole_edges} edges are not filled automatically)"
        )
        if require_watertight:
            raise MeshError(
                reason + "; close the mesh in a mesh editor, or raise max_hole_edges if the holes are small and flat",
                source,
            )
        warnings.warn(reason + "; using it open (inside/outside is not defined)", GraspQPWarning, stacklevel=2)
    elif report.changed and not (report.watertight_before and was_volume):
        warnings.warn(
            f"{where} was not a watertight volume ({report.open_edges_before} open edges, "
            f"{report.nonmanifold_edges_before} edges shared by more than two triangles); repaired it: "
            + "; ".join(report.actions),
            GraspQPWarning,
            stacklevel=2,
        )
    return repaired, report


# ---------------------------------------------------------------------- specs


def parse_spec(text: str, fingertip_radius: float = 0.0) -> Surface:
    """The analytic surface named by ``text`` (metres), for a fingertip of ``fingertip_radius``.

    ``sphere:R`` -> :class:`Sphere`; ``ellipsoid:a,b,c`` (semi-axes) -> :class:`Ellipsoid`
    (point contacts; with ``fingertip_radius > 0`` the offset of a 20,480-triangle
    ellipsoid mesh, since the offset of an ellipsoid is not an ellipsoid);
    ``box:x,y,z`` (full side lengths) -> offset :class:`Box`; ``cylinder:R,H`` (axis z)
    -> offset :class:`Cylinder`. All are centred at the origin. Box and cylinder need
    ``fingertip_radius > 0`` (their edges are sharp).

    Raises:
        UnknownNameError: unknown kind.
        InvalidInputError: not ``kind:numbers``, wrong count of numbers, a number that does
            not parse or is not > 0.
    """
    if not isinstance(text, str):
        raise InvalidInputError(f"an object spec must be a string, got {type(text).__name__}", "spec")
    examples = ", ".join(f"{kind}:{numbers}" for kind, (numbers, _) in SPEC_KINDS.items())
    kind, separator, body = text.strip().partition(":")
    kind = kind.strip().lower()
    if not separator:
        raise InvalidInputError(f"object spec {text!r} must look like kind:numbers, one of {examples}", "spec")
    if kind not in SPEC_KINDS:
        raise UnknownNameError("object spec kind", kind, tuple(SPEC_KINDS))
    numbers_text, meaning = SPEC_KINDS[kind]
    expected = numbers_text.count(",") + 1
    parts = [part.strip() for part in body.split(",")] if body.strip() else []
    if len(parts) != expected:
        raise InvalidInputError(
            f"{kind} needs {expected} number{'s' if expected > 1 else ''} {kind}:{numbers_text} "
            f"({meaning}, metres), got {len(parts)} in {text!r}",
            "spec",
        )
    try:
        values = [float(part) for part in parts]
    except ValueError:
        raise InvalidInputError(f"{text!r}: {kind}:{numbers_text} must be numbers ({meaning}, metres)", "spec") from None
    if not all(np.isfinite(value) and value > 0 for value in values):
        raise InvalidInputError(f"{text!r}: every number ({meaning}) must be finite and > 0", "spec")
    if kind == "sphere":
        return Sphere(values[0], fingertip_radius=fingertip_radius)
    if kind == "ellipsoid":
        ellipsoid = Ellipsoid(values)
        if fingertip_radius == 0:
            return ellipsoid
        return OffsetSurface(ellipsoid.to_mesh(subdivisions=5), fingertip_radius)
    if kind == "box":
        return Box(values, fingertip_radius)
    return Cylinder(values[0], values[1], fingertip_radius)


# ---------------------------------------------------------------------- bundled and any


def bundled_meshes() -> dict[str, Path]:
    """Name -> path of each mesh in the repository's ``meshes/`` (e.g. ``"towel_roll"``).

    Found relative to the package (``graspqp/../meshes``), so it works from a source
    checkout or an editable install; empty if that directory is absent.
    """
    if not _MESH_DIR.is_dir():
        return {}
    return {path.stem: path for path in sorted(_MESH_DIR.glob("*.stl"))}


_SPEC_PATTERN = re.compile(r"^\s*([A-Za-z_]+)\s*:")


def load_surface(obj: Any, fingertip_radius: float) -> Surface:
    """The surface a fingertip centre of radius ``fingertip_radius`` moves on, from ``obj``.

    ``obj`` may be: a :class:`Surface` (returned unchanged); a ``trimesh.Trimesh``; an
    analytic spec (``"ellipsoid:0.03,0.06,0.09"``, see :func:`parse_spec`); a bundled
    mesh name (``"towel_roll"``, see :func:`bundled_meshes`); or a mesh file path. A mesh
    is repaired (:func:`repair_mesh`) and wrapped in an :class:`OffsetSurface`, which needs
    ``fingertip_radius > 0``.

    Raises:
        InvalidInputError: unusable ``obj`` type or radius, or a bad spec.
        UnknownNameError: a spec of an unknown kind.
        MeshError: a missing, unreadable, empty or unrepairable mesh.
    """
    import trimesh

    if isinstance(obj, Surface):
        return obj
    if isinstance(obj, trimesh.Trimesh):
        return _mesh_surface(obj, fingertip_radius)
    if not isinstance(obj, (str, os.PathLike)):
        raise InvalidInputError(
            f"cannot make a surface from {type(obj).__name__}: give a Surface, a trimesh, a spec "
            "like 'sphere:0.05', a bundled mesh name or a mesh file path",
            "object",
        )
    text = str(obj).strip()
    bundled = bundled_meshes()
    match = _SPEC_PATTERN.match(text)
    if match and not Path(text).exists():
        if match.group(1).lower() in SPEC_KINDS or len(match.group(1)) > 1:
            # One-letter prefixes are Windows drive letters: treat those as paths.
            return parse_spec(text, fingertip_radius)
    if text in bundled:
        return _mesh_surface(load_mesh(bundled[text]), fingertip_radius)
    return _mesh_surface(load_mesh(text), fingertip_radius)


def _mesh_surface(mesh: Any, fingertip_radius: float) -> OffsetSurface:
    try:
        radius = float(fingertip_radius)
    except (TypeError, ValueError):
        raise InvalidInputError(f"fingertip_radius must be a number, got {fingertip_radius!r}", "fingertip_radius") from None
    if not np.isfinite(radius) or radius <= 0:
        raise InvalidInputError(
            "a mesh's facets make point contacts ill-defined: give a rounded fingertip, "
            f"fingertip_radius > 0 (metres), got {fingertip_radius!r}",
            "fingertip_radius",
        )
    repaired, _ = repair_mesh(mesh)
    return OffsetSurface(repaired, radius)
