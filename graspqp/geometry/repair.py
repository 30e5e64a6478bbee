"""Mesh repair: make a scan a closed, outward-wound volume, or say why it cannot be one.

trimesh does most of the work: :meth:`trimesh.Trimesh.remove_infinite_values`,
:meth:`~trimesh.Trimesh.merge_vertices`, :meth:`~trimesh.Trimesh.update_faces` with
:meth:`~trimesh.Trimesh.unique_faces`, :func:`trimesh.repair.fix_winding` and
:func:`trimesh.repair.fix_inversion` (per body). Three pieces are graspqp's own, because
trimesh's versions give a different mesh (``tests/geometry/test_repair.py`` shows each):

* degenerate triangles are those :func:`~graspqp.geometry.meshes.degenerate_faces` flags,
  the ones the offset surface refuses (trimesh's ``nondegenerate_faces`` tests an
  absolute 1e-8 m height instead: it keeps tiny triangles the offset surface refuses);
* a duplicate pair wound oppositely is a zero-thickness fin (two sides of one membrane, as
  in several YCB scans) and both copies go (``unique_faces`` keeps one, which leaves its
  edges open);
* holes of at most ``max_hole_edges`` boundary edges are closed by a fan about the loop's
  centroid, larger ones are refused (``trimesh.repair.fill_holes`` closes only triangles
  and quads, or with ``use_fan`` fans from a loop vertex, folding over non-convex loops,
  and has no size limit).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import GraspQPWarning, InvalidInputError, MeshError
from .meshes import degenerate_faces, mesh_edges

__all__ = ["RepairReport", "fill_small_holes", "fin_faces", "repair_mesh"]

Array = NDArray[np.float64]


@dataclass
class RepairReport:
    """What :func:`repair_mesh` found and did. ``actions`` lists the changes in words.

    ``flipped_faces`` counts the triangles whose winding changed; ``inverted_bodies`` the
    closed bodies :func:`trimesh.repair.fix_inversion` turned after the winding was made
    consistent (which way :func:`trimesh.repair.fix_winding` leaves an inconsistently
    wound body depends on the face its walk starts from, so this count may differ from
    graspqp 0.1.0's own walk; the repaired triangles are the same).
    """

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


def fin_faces(faces: NDArray[np.int64]) -> NDArray[np.bool_]:
    """(F,) mask of the back-to-back duplicate pairs: the same three vertices wound oppositely.

    In each group of identical triangles, as many (first-listed) copies of each orientation
    as the rarer orientation has are paired off; the rest are ordinary duplicates.
    """
    fins = np.zeros(faces.shape[0], dtype=bool)
    if faces.shape[0] == 0:
        return fins
    _, inverse, counts = np.unique(np.sort(faces, axis=1), axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    # Orientation = parity of the rotation that puts the smallest vertex first.
    first = np.argmin(faces, axis=1)
    rows = np.arange(faces.shape[0])
    forward = faces[rows, (first + 1) % 3] < faces[rows, (first + 2) % 3]
    for group in np.flatnonzero(counts > 1).tolist():
        members = np.flatnonzero(inverse == group)
        ahead, back = members[forward[members]], members[~forward[members]]
        pairs = min(len(ahead), len(back))
        fins[ahead[:pairs]] = fins[back[:pairs]] = True
    return fins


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


def _boundary_loops(faces: NDArray[np.int64]) -> tuple[list[list[int]], list[int]]:
    """Simple boundary loops (each boundary edge u -> v as its one face runs it), and the
    lengths of boundary chains that do not close."""
    edges = mesh_edges(faces)
    boundary = edges.directed[edges.counts[edges.edge_of_slot] == 1]
    outgoing: dict[int, list[int]] = {}
    for u, v in boundary.tolist():
        outgoing.setdefault(u, []).append(v)
    loops: list[list[int]] = []
    unclosed: list[int] = []
    # Trace loops edge by edge (a boundary may touch itself at a vertex: each pass through
    # such a vertex takes a still-unused outgoing edge); a loop closes at its start vertex.
    for start in list(outgoing):
        while outgoing.get(start):
            loop, closed = [start], False
            while len(loop) <= 4 * boundary.shape[0]:
                options = outgoing.get(loop[-1])
                if not options:
                    break
                following = options.pop()
                if following == start:
                    closed = True
                    break
                loop.append(following)
            if closed:
                loops.extend(_simple_cycles(loop))
            else:
                unclosed.append(len(loop))
    return loops, unclosed


def fill_small_holes(
    vertices: Array, faces: NDArray[np.int64], max_edges: int
) -> tuple[Array, NDArray[np.int64], int, int, list[int]]:
    """Close boundary loops of at most ``max_edges`` edges with a fan about their centroid.

    A boundary edge u -> v (its one face runs u -> v) gets the new triangle (v, u, c), which
    is wound consistently with that face; a 3-edge loop gets one triangle. A fan with a
    degenerate triangle (a sliver hole with collinear boundary) is not added. Returns the
    new arrays, the holes filled, the triangles added, and the sizes of the loops left open.
    """
    loops, unfilled = _boundary_loops(faces)
    new_vertices, new_faces = [vertices], [faces]
    next_vertex = vertices.shape[0]
    filled = added = 0
    for loop in loops:
        if len(loop) > max_edges:
            unfilled.append(len(loop))
            continue
        if len(loop) == 3:
            patch_vertices = vertices[:0]
            triangles = [[loop[2], loop[1], loop[0]]]
        else:
            patch_vertices = vertices[loop].mean(axis=0, keepdims=True)
            triangles = [[loop[(i + 1) % len(loop)], loop[i], next_vertex] for i in range(len(loop))]
        patch = np.array(triangles, dtype=np.int64)
        if np.any(degenerate_faces(np.concatenate(new_vertices + [patch_vertices]), patch)):
            unfilled.append(len(loop))
            continue
        new_vertices.append(patch_vertices)
        next_vertex += patch_vertices.shape[0]
        new_faces.append(patch)
        filled += 1
        added += len(triangles)
    return np.concatenate(new_vertices), np.concatenate(new_faces), filled, added, unfilled


def _edge_state(faces: NDArray[np.int64]) -> tuple[int, int]:
    """(open edges, edges shared by more than two triangles)."""
    counts = mesh_edges(faces).counts
    return int(np.sum(counts == 1)), int(np.sum(counts > 2))


def _drop_faces(work: Any, report: RepairReport) -> None:
    """Drop non-finite, degenerate and duplicate triangles and merge coincident vertices, in place."""
    before = len(work.faces)
    work.remove_infinite_values()
    report.nonfinite_faces = before - len(work.faces)
    if report.nonfinite_faces:
        report.actions.append(f"dropped {report.nonfinite_faces} triangles with NaN/inf vertices")
    work.remove_unreferenced_vertices()
    before = len(work.vertices)
    work.merge_vertices()
    report.merged_vertices = before - len(work.vertices)
    if report.merged_vertices:
        report.actions.append(f"merged {report.merged_vertices} coincident vertices")
    degenerate = degenerate_faces(np.asarray(work.vertices), np.asarray(work.faces))
    report.degenerate_faces = int(degenerate.sum())
    work.update_faces(~degenerate)
    if report.degenerate_faces:
        report.actions.append(f"dropped {report.degenerate_faces} degenerate (zero-area) triangles")
    before = len(work.faces)
    work.update_faces(~fin_faces(np.asarray(work.faces)))
    work.update_faces(work.unique_faces())
    report.duplicate_faces = before - len(work.faces)
    if report.duplicate_faces:
        report.actions.append(f"dropped {report.duplicate_faces} duplicate triangles")


def _orient(work: Any, report: RepairReport) -> None:
    """Make the winding consistent and every closed body outward, in place."""
    import trimesh

    faces = np.array(work.faces)
    trimesh.repair.fix_winding(work)
    wound = np.array(work.faces)
    # A body of zero volume (flat, or inside-out and open) divides by zero in trimesh's
    # centre-of-mass; its orientation is then left as it is, and no numpy warning reaches the user.
    with np.errstate(divide="ignore", invalid="ignore"):
        trimesh.repair.fix_inversion(work, multibody=True)
    inverted = np.any(np.asarray(work.faces) != wound, axis=1)
    if inverted.any():
        labels = trimesh.graph.connected_component_labels(work.face_adjacency, node_count=len(work.faces))
        report.inverted_bodies = int(np.unique(labels[inverted]).size)
    report.flipped_faces = int(np.sum(np.any(np.asarray(work.faces) != faces, axis=1)))
    if report.flipped_faces:
        report.actions.append(f"reversed {report.flipped_faces} triangles to make the winding consistent and outward")


def _verdict(report: RepairReport, where: str, source: str | None, max_hole_edges: int,
             require_watertight: bool, was_volume: bool) -> None:
    """Refuse (MeshError) or warn (GraspQPWarning) as the report says."""
    if not report.watertight:
        reason = (
            f"{where} is not watertight: {report.open_edges_after} open edges"
            + (f" in holes of {sorted(report.unfilled_holes, reverse=True)[:5]} edges" if report.unfilled_holes else "")
            + (f", {report.nonmanifold_edges_after} edges shared by more than two triangles"
               if report.nonmanifold_edges_after else "")
            + f" (holes larger than {max_hole_edges} edges are not filled automatically)"
        )
        if require_watertight:
            raise MeshError(
                reason + "; close the mesh in a mesh editor, or raise max_hole_edges if the holes are small and flat",
                source,
            )
        warnings.warn(reason + "; using it open (inside/outside is not defined)", GraspQPWarning, stacklevel=3)
    elif report.changed and not (report.watertight_before and was_volume):
        warnings.warn(
            f"{where} was not a watertight volume ({report.open_edges_before} open edges, "
            f"{report.nonmanifold_edges_before} edges shared by more than two triangles); repaired it: "
            + "; ".join(report.actions),
            GraspQPWarning,
            stacklevel=3,
        )


def repair_mesh(mesh: Any, *, max_hole_edges: int = 32, require_watertight: bool = True) -> tuple[Any, RepairReport]:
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
    faces = np.array(mesh.faces, dtype=np.int64).reshape(-1, 3)
    report = RepairReport(source=source, faces_before=int(faces.shape[0]))
    if faces.shape[0] == 0:
        raise MeshError(f"{where} is empty (no triangles); nothing to repair", source)
    report.open_edges_before, report.nonmanifold_edges_before = _edge_state(faces)
    report.watertight_before = bool(mesh.is_watertight)
    with np.errstate(divide="ignore", invalid="ignore"):  # trimesh's centre of mass of a zero-volume mesh
        was_volume = bool(mesh.is_volume)

    work = trimesh.Trimesh(vertices=np.array(mesh.vertices, dtype=np.float64), faces=faces, process=False)
    _drop_faces(work, report)
    if len(work.faces) == 0:
        raise MeshError(f"nothing is left of {where} after dropping degenerate and duplicate triangles", source)
    vertices, faces, report.holes_filled, report.hole_faces_added, report.unfilled_holes = fill_small_holes(
        np.array(work.vertices, dtype=np.float64), np.array(work.faces, dtype=np.int64), max_hole_edges
    )
    if report.holes_filled:
        report.actions.append(
            f"filled {report.holes_filled} holes of <= {max_hole_edges} edges with {report.hole_faces_added} triangles"
        )
    repaired = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    _orient(repaired, report)
    repaired.remove_unreferenced_vertices()
    if source:
        repaired.metadata["file_name"] = source
    report.faces_after = len(repaired.faces)
    report.open_edges_after, report.nonmanifold_edges_after = _edge_state(np.asarray(repaired.faces, dtype=np.int64))
    report.watertight = bool(repaired.is_watertight)
    report.is_volume = bool(repaired.is_volume)
    _verdict(report, where, source, max_hole_edges, require_watertight, was_volume)
    return repaired, report
