"""INPUTS of a dataset run as a list of objects: mesh files, folders, manifests, specs.

An input is, in this order of checks:

- a folder: every mesh in it and below (``.stl .obj .ply .glb .gltf .off``), sorted by
  path; the id is the path below the folder without its suffix, ``/`` written ``__``;
- a manifest ``.csv`` or ``.json``: one object per row with ``path`` (required; relative to
  the manifest's folder), ``id``, ``scale`` (applied to the mesh's vertices, default 1)
  and ``mass`` (kg, kept for physics validation); JSON is a list of such objects (or of
  paths), or ``{"objects": [...]}``;
- an analytic spec (``sphere:0.05``, ``ellipsoid:0.03,0.06,0.09``...);
- a bundled mesh name (``towel_roll``);
- otherwise a mesh file. A missing or unreadable one is not an error here: the run records
  it as skipped, with the reason, and goes on.

Ids are the partition names: letters, digits, ``. _ -`` (others become ``_``); two objects
with one id are an error before anything runs.
"""

from __future__ import annotations

import csv
import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

from .._validate import as_path
from ..errors import InvalidInputError
from .errors import DatasetError

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off")
MANIFEST_SUFFIXES = (".csv", ".json")
MANIFEST_COLUMNS = ("path", "id", "scale", "mass")
_SPEC = re.compile(r"^\s*[A-Za-z_]{2,}\s*:")
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


@dataclass(frozen=True)
class ObjectSpec:
    """One object of a run.

    Attributes:
        id: unique name, also the partition directory ``object=<id>``.
        source: the mesh file path, or the analytic spec text.
        kind: "mesh" or "spec".
        scale: factor applied to the mesh's vertices (1 for a spec).
        mass: the object's mass in kg, or None (used by physics validation only).
    """

    id: str
    source: str
    kind: str = "mesh"
    scale: float = 1.0
    mass: float | None = None


def safe_id(text: str) -> str:
    """``text`` with every run of characters outside ``[A-Za-z0-9._-]`` replaced by ``_``."""
    cleaned = _UNSAFE.sub("_", text.strip()).strip("_")
    return cleaned or "object"


def content_hash(spec: ObjectSpec) -> str | None:
    """SHA-256 (hex) of the mesh file's bytes, or of ``spec:<text>`` for a spec; None if unreadable."""
    if spec.kind == "spec":
        return hashlib.sha256(f"spec:{spec.source.strip()}".encode("utf-8")).hexdigest()
    digest = hashlib.sha256()
    try:
        with open(spec.source, "rb") as file:
            for block in iter(lambda: file.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return None
    return digest.hexdigest()


def _number(value: Any, name: str, where: str, default: float | None) -> float | None:
    if value is None or (isinstance(value, str) and not value.strip()):
        return default
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise DatasetError(f"{where}: {name} {value!r} is not a number", where) from None
    if not number > 0 or number == float("inf"):
        raise DatasetError(f"{where}: {name} must be finite and > 0, got {value!r}", where)
    return number


def _entry(row: Any, base: Path, where: str) -> ObjectSpec:
    """One manifest row (a mapping, or a bare path string) as an ObjectSpec."""
    if isinstance(row, str):
        row = {"path": row}
    if not isinstance(row, dict):
        raise DatasetError(f"{where}: an entry must be an object with 'path' (or a path string), got {row!r}", where)
    unknown = sorted(set(row) - set(MANIFEST_COLUMNS))
    if unknown:
        raise DatasetError(f"{where}: unknown field(s) {', '.join(unknown)}; the fields are {', '.join(MANIFEST_COLUMNS)}", where)
    text = str(row.get("path") or "").strip()
    if not text:
        raise DatasetError(f"{where}: 'path' is missing or empty", where)
    spec = _classify(text, base)
    scale = _number(row.get("scale"), "scale", where, 1.0)
    if spec.kind == "spec" and scale != 1.0:
        raise DatasetError(f"{where}: scale applies to mesh files; write the spec {text!r} with scaled numbers", where)
    given_id = str(row.get("id") or "").strip()
    if given_id and safe_id(given_id) != given_id:
        raise DatasetError(f"{where}: id {given_id!r} may only hold letters, digits and . _ -", where)
    return ObjectSpec(given_id or spec.id, spec.source, spec.kind, scale, _number(row.get("mass"), "mass", where, None))


def read_manifest(path: Path) -> list[ObjectSpec]:
    """The objects a CSV or JSON manifest lists (see the module docstring)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise DatasetError(f"cannot read manifest {path}: {error}", str(path)) from None
    if path.suffix.lower() == ".csv":
        reader = csv.DictReader(text.splitlines())
        rows: Iterable[Any] = [{key.strip(): value for key, value in row.items() if key} for row in reader]
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise DatasetError(f"manifest {path} is not valid JSON: {error}", str(path)) from None
        rows = data.get("objects") if isinstance(data, dict) else data
        if not isinstance(rows, list):
            raise DatasetError(f"manifest {path} must be a list of objects or {{\"objects\": [...]}}", str(path))
    return [_entry(row, path.resolve().parent, f"{path} entry {index}") for index, row in enumerate(rows)]


def _classify(text: str, base: Path) -> ObjectSpec:
    """A single path/spec/bundled name (no folder, no manifest) as an ObjectSpec."""
    from .trials import bundled_mesh_paths

    candidate = Path(text) if Path(text).is_absolute() else base / text  # absolute: workers run elsewhere
    if not candidate.exists() and _SPEC.match(text):
        return ObjectSpec(safe_id(text.replace(":", "-").replace(",", "-")), text.strip(), "spec")
    bundled = bundled_mesh_paths()
    if not candidate.exists() and text in bundled:
        candidate = bundled[text]
    return ObjectSpec(safe_id(candidate.stem if candidate.suffix.lower() in MESH_SUFFIXES else candidate.name), str(candidate))


def _folder(folder: Path) -> list[ObjectSpec]:
    folder = folder.resolve()  # absolute: a Ray worker runs in another directory
    meshes = sorted(path for path in folder.rglob("*") if path.is_file() and path.suffix.lower() in MESH_SUFFIXES)
    if not meshes:
        raise DatasetError(f"folder {folder} holds no mesh ({', '.join(MESH_SUFFIXES)})", str(folder))
    return [
        ObjectSpec(safe_id("__".join(path.relative_to(folder).with_suffix("").parts)), str(path)) for path in meshes
    ]


def resolve_inputs(inputs: Sequence[str]) -> list[ObjectSpec]:
    """Every object named by ``inputs``, in order.

    Raises:
        DatasetError: no inputs, an empty folder, an unreadable or malformed manifest, or
            two objects with one id (the message names them).
        InvalidInputError: ``inputs`` is not a list of paths or specs (one string is refused:
            it would be read as one input per character).
    """
    if isinstance(inputs, (str, bytes)) or not isinstance(inputs, (list, tuple)):
        raise InvalidInputError(f"inputs must be a list of paths or specs, got {type(inputs).__name__}", "inputs")
    for item in inputs:
        as_path(item, "inputs")
    if not inputs:
        raise DatasetError("no inputs: give mesh files, folders, manifests (.csv/.json) or specs")
    objects: list[ObjectSpec] = []
    for text in inputs:
        path = Path(text)
        if path.is_dir():
            objects += _folder(path)
        elif path.suffix.lower() in MANIFEST_SUFFIXES:
            if not path.is_file():
                raise DatasetError(f"manifest not found: {path}", str(path))
            objects += read_manifest(path)
        else:
            objects.append(_classify(str(text), Path.cwd()))
    seen: dict[str, ObjectSpec] = {}
    for spec in objects:
        if spec.id in seen:
            raise DatasetError(
                f"two objects have the id {spec.id!r}: {seen[spec.id].source} and {spec.source}; "
                "give them ids in a manifest (path,id,...)", spec.source)
        seen[spec.id] = spec
    return objects
