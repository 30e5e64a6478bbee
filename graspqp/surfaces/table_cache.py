"""A disk cache of what a mesh's :class:`~graspqp.surfaces.offset.OffsetSurface` builds once: its tables and facts.

Building the offset tables of a 16k-face scan takes ~0.1 s, trimesh's convexity, watertightness
and volume ~0.03 s, and the repair check of :func:`~graspqp.geometry.repair.repair_mesh` ~0.15 s:
most of the time to a scan's first step. They are pure functions of the mesh's content and of
the code that computes them, so they are kept on disk, keyed by

    SHA-256(format version, numpy and trimesh versions, the source of offset_tables.py
            (tables) or repair.py (repair verdict), vertices (float64), faces (int64))

so a changed mesh or a changed builder never meets an old entry. Layout, under
``$GRASPQP_CACHE_DIR`` (else ``$XDG_CACHE_HOME/graspqp``, else ``~/.cache/graspqp``; the root
:func:`graspqp.caches.cache_root` shares with the physics decompositions), folder ``offset_tables/``:

* ``<key>.npz`` — the :class:`~graspqp.surfaces.offset_tables.OffsetTables` and the facts
  (is_convex, is_watertight, volume), with a CRC-32 of the payload;
* ``<key>.clean`` — the verdict "repair_mesh returns this mesh unchanged" (the only verdict
  kept: a mesh that needs repairs is repaired, and warned about, every time).

Entries are written atomically (:mod:`graspqp.atomic`) and never trusted: an entry whose
checksum, key, format, shapes or face rows (vertex ids and corners against the mesh) do not
match is ignored and rewritten. Meshes under :data:`MIN_CACHED_FACES` faces are not cached
(they build in milliseconds); the folder is kept under :data:`MAX_CACHE_BYTES` (1 GiB), least
recently used entries deleted first. ``GRASPQP_NO_TABLE_CACHE`` set to anything but "" or "0"
turns the cache off (nothing read, nothing written); a cache directory that cannot be
written is skipped silently.
"""

from __future__ import annotations

import hashlib
import io
import os
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..atomic import AtomicOutputs
from ..caches import cache_root
from .offset_tables import ROW_WIDTH, OffsetTables

__all__ = ["DISABLE_VARIABLE", "MAX_CACHE_BYTES", "MIN_CACHED_FACES", "MeshFacts", "cache_directory", "mesh_key", "read_clean_verdict",
           "read_tables", "write_clean_verdict", "write_tables"]

Array = NDArray[np.float64]

#: Set to anything but "" or "0" to neither read nor write the cache.
DISABLE_VARIABLE = "GRASPQP_NO_TABLE_CACHE"
#: Meshes with fewer faces are not cached.
MIN_CACHED_FACES = 4096
#: The folder is kept under this many bytes: after a write, the least recently used entries go.
MAX_CACHE_BYTES = 1 << 30
_FORMAT = "graspqp-offset-tables-1"
_HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class MeshFacts:
    """trimesh's verdicts on a mesh that an OffsetSurface needs (computed once, cached with the tables)."""

    is_convex: bool
    is_watertight: bool
    volume: float


def cache_directory() -> Path:
    """The folder of the entries: :func:`graspqp.caches.cache_root` / ``offset_tables``."""
    return cache_root() / "offset_tables"


def _enabled(faces: NDArray[np.int64]) -> bool:
    return os.environ.get(DISABLE_VARIABLE, "") in ("", "0") and faces.shape[0] >= MIN_CACHED_FACES


def mesh_key(vertices: Array, faces: NDArray[np.int64], purpose: str) -> str:
    """The entry name of a mesh for ``purpose`` "tables" or "repair" (see the module docstring)."""
    import trimesh

    source = _HERE / "offset_tables.py" if purpose == "tables" else _HERE.parent / "geometry" / "repair.py"
    digest = hashlib.sha256()
    for part in (_FORMAT, purpose, np.__version__, trimesh.__version__, str(vertices.shape), str(faces.shape)):
        digest.update(part.encode() + b"\0")
    digest.update(source.read_bytes())
    digest.update(np.ascontiguousarray(vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(faces, dtype=np.int64).tobytes())
    return digest.hexdigest()


def _payload_digest(arrays: dict[str, np.ndarray]) -> str:
    """CRC-32 of every member but the checksum (names, shapes, dtypes, bytes): catches a corrupt file, fast."""
    crc = 0
    for name in sorted(arrays):
        if name != "checksum":
            array = np.ascontiguousarray(arrays[name])
            crc = zlib.crc32(f"{name}{array.shape}{array.dtype.str}".encode(), crc)
            crc = zlib.crc32(memoryview(array).cast("B") if array.size else b"", crc)
    return f"{crc:08x}"


def _write(path: Path, data: bytes) -> None:
    """Write ``data`` atomically; a cache that cannot be written is skipped (it is only a cache)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with AtomicOutputs() as outputs:
            outputs.reserve(path).write_bytes(data)
            outputs.commit()
    except OSError:
        pass


def write_tables(key: str, tables: OffsetTables, facts: MeshFacts, faces: NDArray[np.int64]) -> None:
    """Store ``tables`` and ``facts`` of the mesh named ``key`` (unless the cache is off or the mesh small)."""
    if not _enabled(faces):
        return
    walk = tables.vertex_dirs is not None and tables.vertex_faces is not None
    arrays: dict[str, np.ndarray] = {
        "format": np.array(_FORMAT), "key": np.array(key), "face_table": tables.face_table,
        "feature_table": tables.feature_table,
        "numbers": np.array([tables.scale, tables.reflex_edge_count, facts.is_convex, facts.is_watertight,
                             facts.volume, walk], dtype=np.float64),
        "vertex_dirs": tables.vertex_dirs if walk else np.zeros((0, 0)),
        "vertex_faces": tables.vertex_faces if walk else np.zeros((0, 0), dtype=np.int64),
    }
    arrays["checksum"] = np.array(_payload_digest(arrays))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    _write(cache_directory() / f"{key}.npz", buffer.getvalue())
    _evict(cache_directory(), MAX_CACHE_BYTES)


def _evict(folder: Path, budget: int) -> None:
    """Delete the least recently used entries (oldest modification time; a hit renews it) beyond ``budget`` bytes."""
    try:
        entries = [(entry.stat().st_mtime, entry.stat().st_size, entry.path) for entry in os.scandir(folder)
                   if entry.is_file() and entry.name.endswith(".npz")]
    except OSError:
        return
    total = sum(size for _, size, _ in entries)
    for _, size, path in sorted(entries):
        if total <= budget:
            break
        try:
            os.unlink(path)
        except OSError:
            pass
        total -= size


def read_tables(key: str, vertices: Array, faces: NDArray[np.int64]) -> tuple[OffsetTables, MeshFacts] | None:
    """The cached tables and facts of the mesh named ``key``, or None (missing, off, or failing any check)."""
    if not _enabled(faces):
        return None
    path = cache_directory() / f"{key}.npz"
    try:
        with np.load(path, allow_pickle=False) as stored:
            arrays = {name: stored[name] for name in stored.files}
    except Exception:  # missing, truncated, not a zip, a bad member: a miss, rebuilt and rewritten
        return None
    if not _valid(arrays, key, vertices, faces):
        return None
    try:
        os.utime(path)  # recently used: the last to be evicted
    except OSError:
        pass
    scale, reflex, convex, watertight, volume, walk = arrays["numbers"].tolist()
    tables = OffsetTables(float(scale), arrays["face_table"], arrays["feature_table"], int(reflex),
                          arrays["vertex_dirs"] if walk else None, arrays["vertex_faces"] if walk else None)
    return tables, MeshFacts(bool(convex), bool(watertight), float(volume))


def _valid(arrays: dict[str, np.ndarray], key: str, vertices: Array, faces: NDArray[np.int64]) -> bool:
    """Every check of the module docstring: names, format, key, checksum, shapes, and the face rows against the mesh."""
    names = {"format", "key", "face_table", "feature_table", "numbers", "vertex_dirs", "vertex_faces", "checksum"}
    if set(arrays) != names or str(arrays["format"]) != _FORMAT or str(arrays["key"]) != key:
        return False
    if str(arrays["checksum"]) != _payload_digest(arrays):
        return False
    face_table, feature_table, numbers = arrays["face_table"], arrays["feature_table"], arrays["numbers"]
    if face_table.shape != (faces.shape[0], ROW_WIDTH) or numbers.shape != (6,) or face_table.dtype != np.float64:
        return False
    if feature_table.ndim != 2 or feature_table.shape[1] != 7 or feature_table.shape[0] < faces.shape[0] + vertices.shape[0]:
        return False
    return bool(np.array_equal(face_table[:, 33:36], faces) and np.array_equal(face_table[:, 0:3], vertices[faces[:, 0]]))


def read_clean_verdict(key: str, faces: NDArray[np.int64]) -> bool:
    """Whether the cache says repair_mesh returns the mesh named ``key`` unchanged."""
    if not _enabled(faces):
        return False
    try:
        return (cache_directory() / f"{key}.clean").read_text(encoding="utf-8") == f"{_FORMAT} {key} clean\n"
    except (OSError, UnicodeDecodeError):
        return False


def write_clean_verdict(key: str, faces: NDArray[np.int64]) -> None:
    """Record that repair_mesh returned the mesh named ``key`` unchanged."""
    if _enabled(faces):
        _write(cache_directory() / f"{key}.clean", f"{_FORMAT} {key} clean\n".encode())
