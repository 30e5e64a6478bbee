"""Triangle meshes: reading files, the bundled meshes, edge tables, degenerate faces and
convex slab pieces.

* :func:`load_mesh` reads STL, OBJ, PLY or GLB (a scene is concatenated into one mesh).
* :func:`bundled_meshes` names the meshes shipped in the repository's ``meshes/``.
* :func:`mesh_edges` and :func:`degenerate_faces` are the edge table and the zero-area
  test shared by the mesh repair and the offset surface's tables.
* :func:`convex_pieces` splits a closed mesh into convex slab hulls (collision limits).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._validate import LENGTH_MAX
from ..errors import GraspQPWarning, InvalidInputError, MeshError
from .bundled import MESH_DIR, bundled_meshes  # noqa: F401  (re-exported: their old home)
from .solids import SPEC_KINDS

__all__ = ["MESH_FORMATS", "MeshEdges", "bundled_meshes", "convex_pieces", "degenerate_faces", "load_mesh", "mesh_edges"]

Array = NDArray[np.float64]

#: File extensions :func:`load_mesh` reads (the first four are tested).
MESH_FORMATS = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off")

# A mesh larger than this (metres) is probably in millimetres.
SUSPICIOUSLY_LARGE = 5.0

# A triangle whose doubled area is at most this times the mesh size squared is degenerate.
DEGENERATE_AREA = 1e-12


def _check_mesh_file(file: Path) -> str:
    """The file's lower-case suffix, after refusing a missing file, a directory or an unknown format."""
    where = str(file)
    if any(len(os.fsencode(part)) > 255 for part in file.parts):  # would be OSError: File name too long
        raise MeshError(f"mesh file name longer than 255 bytes: {where[:60]}...", where[:60])
    try:
        os.stat(file)
    except PermissionError:  # os.path.exists would say "missing"
        raise MeshError(f"cannot reach {where}: permission denied (a folder on its path is not searchable)",
                        where) from None
    except (FileNotFoundError, NotADirectoryError):
        pass  # said below, with the bundled names and specs
    except OSError as error:
        raise MeshError(f"cannot reach {where}: {error.strerror or error}", where) from None
    if not os.path.exists(file):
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
    return suffix


def _refuse_non_finite(mesh: Any, where: str) -> None:
    """MeshError naming the first vertex with a NaN or infinite coordinate."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    bad = np.flatnonzero(~np.all(np.isfinite(vertices), axis=1))
    if bad.size:
        raise MeshError(
            f"{where} has {bad.size} vertices with NaN or infinite coordinates (first: vertex {int(bad[0])}, "
            f"{vertices[bad[0]].tolist()}); the file is corrupt: re-export it",
            where,
        )
    largest = float(np.abs(vertices).max()) if vertices.size else 0.0
    if largest > LENGTH_MAX:  # sums and cross products of such coordinates overflow
        raise MeshError(
            f"{where} has vertex coordinates up to {largest:.3g}, outside the valid ±{LENGTH_MAX:g} m (graspqp works "
            "in metres); scale the mesh",
            where,
        )


def _refuse_flat(mesh: Any, where: str) -> None:
    """MeshError for a mesh whose vertices all lie in one plane (or on one line): a sheet, not a solid.

    Measured by the singular values σ₁ ≥ σ₂ ≥ σ₃ of the centred vertices: flat when σ₃ ≤ 10⁻⁹ σ₁.
    Repairing such a mesh would "close" it into a solid of zero volume.
    """
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    spread = np.linalg.svd(vertices - vertices.mean(axis=0), compute_uv=False) if len(vertices) >= 3 else np.zeros(3)
    if spread.size < 3 or spread[-1] <= 1e-9 * max(float(spread[0]), np.finfo(float).tiny):
        raise MeshError(f"{where} is flat: all its {len(vertices)} vertices lie in one plane (a sheet, not a solid "
                        "object); give a closed mesh of the object", where)


def load_mesh(path: str | os.PathLike[str]) -> Any:
    """Read a triangle mesh file (STL, OBJ, PLY, GLB) as one ``trimesh.Trimesh``.

    A file holding a scene (GLB, multi-object OBJ) is flattened: every mesh instance is
    transformed into the scene frame and concatenated. Units are not converted: graspqp
    works in metres, and a mesh more than 5 m across triggers a
    :class:`~graspqp.errors.GraspQPWarning` (it is probably in millimetres).

    Raises:
        MeshError: the file is missing, has an unsupported extension, cannot be parsed,
            holds no triangles, has non-finite vertices or coordinates beyond ±10³ m, or is
            flat (every vertex in one plane). ``error.path`` is the path.
        InvalidInputError: ``path`` is not a str or os.PathLike.
    """
    import trimesh

    if not isinstance(path, (str, os.PathLike)):
        raise InvalidInputError(f"path must be a file name (str or os.PathLike), got {type(path).__name__}", "path")
    file = Path(path)
    where = str(file)
    suffix = _check_mesh_file(file)
    try:
        with open(file, "rb"):
            pass
    except OSError as error:  # trimesh would report it as a file it could not parse
        raise MeshError(f"cannot read {where}: {error.strerror or error}", where) from None
    try:
        # process=False: trimesh's processing drops NaN/inf vertices (and their faces), so a
        # corrupt file would turn into another object; check the raw vertices first.
        loaded = trimesh.load(where, force=None, process=False)
    except Exception as error:  # trimesh raises many types on bad files
        raise MeshError(
            f"could not parse {where} as a {suffix[1:].upper()} mesh ({type(error).__name__}: {error}); "
            "check that the file is complete and really in that format",
            where,
        ) from None
    if isinstance(loaded, trimesh.Scene):
        meshes = [geometry for geometry in loaded.dump() if isinstance(geometry, trimesh.Trimesh)]
        for mesh in meshes:
            _refuse_non_finite(mesh, where)
            mesh.process()
        loaded = trimesh.util.concatenate(meshes) if meshes else None
    elif isinstance(loaded, trimesh.Trimesh):
        _refuse_non_finite(loaded, where)
        loaded.process()
    if not isinstance(loaded, trimesh.Trimesh):
        kind = "nothing" if loaded is None else type(loaded).__name__
        raise MeshError(f"{where} holds {kind}, not a triangle mesh", where)
    if len(loaded.faces) == 0:
        raise MeshError(f"{where} holds an empty mesh (no triangles); re-export it with its geometry", where)
    if not np.all(np.isfinite(loaded.vertices)):
        raise MeshError(f"{where} has NaN or infinite vertex coordinates; re-export it", where)
    _refuse_flat(loaded, where)
    loaded.metadata["file_name"] = where
    extent = float(np.max(loaded.extents))
    if extent > SUSPICIOUSLY_LARGE:
        warnings.warn(
            f"{where} is {extent:g} m across; graspqp works in metres: if the file is in "
            "millimetres, scale it with mesh.apply_scale(0.001)",
            GraspQPWarning,
            stacklevel=2,
        )
    return loaded


class MeshEdges(NamedTuple):
    """The edges of a triangle list.

    Attributes:
        directed: (3F, 2) directed edges in face order: slot 3f + k is (v_k, v_{k+1}) of face f.
        edges: (E, 2) unique undirected edges (low, high), sorted.
        edge_of_slot: (3F,) the unique edge of each slot.
        counts: (E,) how many slots use each edge (1 open, 2 manifold, > 2 non-manifold).
    """

    directed: NDArray[np.int64]
    edges: NDArray[np.int64]
    edge_of_slot: NDArray[np.int64]
    counts: NDArray[np.int64]


def mesh_edges(faces: NDArray[np.int64]) -> MeshEdges:
    """The :class:`MeshEdges` of (F, 3) faces."""
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)
    if directed.shape[0] == 0:
        empty = np.zeros(0, dtype=np.int64)
        return MeshEdges(directed, np.zeros((0, 2), dtype=np.int64), empty, empty)
    size = int(directed.max()) + 1
    low, high = np.minimum(directed[:, 0], directed[:, 1]), np.maximum(directed[:, 0], directed[:, 1])
    keys, inverse, counts = np.unique(low * size + high, return_inverse=True, return_counts=True)
    return MeshEdges(directed, np.stack([keys // size, keys % size], axis=1), inverse.reshape(-1), counts)


def degenerate_faces(vertices: Array, faces: NDArray[np.int64]) -> NDArray[np.bool_]:
    """(F,) triangles with a repeated vertex or (almost) zero area: ‖(b − a) × (c − a)‖ ≤
    1e-12 s², s the largest side of the vertices' bounding box.

    The offset surface refuses such triangles (no normal); the mesh repair drops them.
    """
    scale = float(np.max(np.ptp(vertices, axis=0))) if vertices.shape[0] else 0.0
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    double_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    return repeated | (double_area <= DEGENERATE_AREA * scale * scale)


def _cross_sections(mesh: Any, axis: int, edges: Array) -> list[Array]:
    """Vertices of the mesh's cross sections at the inner slab planes (none at the ends)."""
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
    return sections


def convex_pieces(mesh: Any, count: int = 8) -> list[tuple[Array, NDArray[np.int64]]]:
    """Convex hulls of ``count`` slabs of a closed mesh along its longest axis.

    Each slab's hull is the hull of the mesh vertices inside it and of the mesh's cross
    sections at its two planes, i.e. exactly the convex hull of that slab of the solid;
    the union of the hulls contains the object.

    Returns:
        a list of (vertices (V, 3), faces (F, 3)) hulls.

    Raises:
        MeshError: no slab has a hull of positive volume (not a closed solid).
    """
    import trimesh

    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    axis = int(np.argmax(mesh.extents))
    low, high = float(mesh.bounds[0, axis]), float(mesh.bounds[1, axis])
    edges = np.linspace(low, high, int(count) + 1)
    sections = _cross_sections(mesh, axis, edges)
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
