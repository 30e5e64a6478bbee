"""From a spec string, a bundled mesh name, a mesh file or a mesh to the Surface a fingertip centre moves on.

* :func:`parse_spec` turns ``"sphere:R"``, ``"ellipsoid:a,b,c"``, ``"box:x,y,z"`` or
  ``"cylinder:R,H"`` (metres) into an analytic surface.
* :func:`load_surface` accepts any of: a Surface, a trimesh, a spec, a bundled mesh name
  (``"towel_roll"``) or a mesh path, and returns the surface a fingertip centre moves on
  (meshes are repaired by :func:`graspqp.geometry.repair.repair_mesh` first).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError, UnknownNameError
from ..geometry.meshes import bundled_meshes, load_mesh
from ..geometry.repair import repair_mesh
from ..geometry.solids import SPEC_KINDS
from .analytic import Box, Cylinder, Ellipsoid, Sphere
from .base import Surface
from .offset import OffsetSurface
from .table_cache import mesh_key, read_clean_verdict, write_clean_verdict

__all__ = ["SPEC_KINDS", "load_surface", "parse_spec"]


def parse_spec(text: str, fingertip_radius: float = 0.0) -> Surface:
    """The analytic surface named by ``text`` (metres), for a fingertip of ``fingertip_radius``.

    ``sphere:R`` -> :class:`Sphere`; ``ellipsoid:a,b,c`` (semi-axes) -> :class:`Ellipsoid`
    (point contacts; with ``fingertip_radius > 0`` the offset of a 20,480-triangle
    ellipsoid mesh, since the offset of an ellipsoid is not an ellipsoid);
    ``box:x,y,z`` (full side lengths) -> offset :class:`Box`; ``cylinder:R,H`` (axis z)
    -> offset :class:`Cylinder`. All are centred at the origin. Box and cylinder need
    ``fingertip_radius > 0`` (their edges are sharp).

    Spelling: the kind is case-insensitive (``Sphere:0.05``) and must be followed directly
    by the colon (``sphere :0.05`` is refused); spaces around the whole spec and around the
    numbers are ignored. Every number is a plain decimal (``0.05``, ``5e-2``), a length within [10⁻⁶, 10³] m.

    Raises:
        UnknownNameError: unknown kind.
        InvalidInputError: not ``kind:numbers``, wrong count of numbers, a number that does
            not parse or is outside [10⁻⁶, 10³] m, a kind with spaces before the colon.
    """
    if not isinstance(text, str):
        raise InvalidInputError(f"an object spec must be a string, got {type(text).__name__}", "spec")
    examples = ", ".join(f"{kind}:{numbers}" for kind, (numbers, _) in SPEC_KINDS.items())
    written, separator, body = text.strip().partition(":")
    if not separator or not _KIND_PATTERN.fullmatch(written):
        raise InvalidInputError(
            f"object spec {text!r} must look like kind:numbers (the kind written right before the colon), "
            f"one of {examples}",
            "spec",
        )
    kind = written.lower()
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
    # Plain decimals only: float() would also take "1_0" (10).
    if not all(_NUMBER_PATTERN.fullmatch(part) for part in parts):
        raise InvalidInputError(f"{text!r}: {kind}:{numbers_text} must be numbers ({meaning}, metres; plain decimals "
                                f"such as 0.05 or 5e-2)", "spec")
    values = [float(part) for part in parts]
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


_KIND_PATTERN = re.compile(r"[A-Za-z_]+")
# nan and inf pass here to be refused as "not finite" below.
_NUMBER_PATTERN = re.compile(r"[+-]?((\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|inf(inity)?|nan)", re.IGNORECASE)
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
    if match and not os.path.exists(text):  # os.path: a spec too long for a file name is no file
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
    return OffsetSurface(_repaired(mesh), radius)


def _repaired(mesh: Any) -> Any:
    """:func:`repair_mesh`'s mesh; a mesh the cache knows it returns unchanged is copied instead of re-checked."""
    import trimesh

    vertices = np.array(mesh.vertices, dtype=np.float64)
    faces = np.array(mesh.faces, dtype=np.int64).reshape(-1, 3)
    key = mesh_key(vertices, faces, "repair")
    source = mesh.metadata.get("file_name") if isinstance(mesh.metadata, dict) else None
    if read_clean_verdict(key, faces):
        copy = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
        if source:
            copy.metadata["file_name"] = source
        return copy
    repaired, report = repair_mesh(mesh)
    if (not report.changed and np.array_equal(repaired.vertices, vertices)
            and np.array_equal(repaired.faces, faces)):
        write_clean_verdict(key, faces)
    return repaired
