"""The disk cache of offset tables and repair verdicts: hits give the same surface; corrupt or stale entries are rebuilt."""

from __future__ import annotations

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

from graspqp.surfaces import offset, table_cache  # noqa: E402
from graspqp.surfaces.load import load_surface  # noqa: E402
from graspqp.surfaces.offset import OffsetSurface  # noqa: E402


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache folder; small meshes cached too."""
    monkeypatch.setenv("GRASPQP_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv(table_cache.DISABLE_VARIABLE, raising=False)
    monkeypatch.setattr(table_cache, "MIN_CACHED_FACES", 0)
    return tmp_path / "offset_tables"


def _mesh():
    return trimesh.creation.icosphere(subdivisions=2, radius=0.05)


def _forbid_building(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the tables were rebuilt")

    monkeypatch.setattr(offset, "build_offset_tables", refuse)


def _same_surface(a: OffsetSurface, b: OffsetSurface) -> None:
    points = a.sample(50, rng=1) + np.random.default_rng(2).normal(scale=0.01, size=(50, 3))
    qa, qb = a.query(points), b.query(points)
    for field in ("point", "normal", "curvature", "distance", "feature"):
        np.testing.assert_array_equal(getattr(qa, field), getattr(qb, field))
    assert (a.is_convex, a.is_watertight, a.reflex_edge_count) == (b.is_convex, b.is_watertight, b.reflex_edge_count)


def test_second_surface_reads_the_tables_from_the_cache(cache, monkeypatch):
    built = OffsetSurface(_mesh(), 0.01)
    assert len(list(cache.glob("*.npz"))) == 1
    _forbid_building(monkeypatch)
    _same_surface(built, OffsetSurface(_mesh(), 0.01))


@pytest.mark.parametrize("damage", ["truncate", "garbage", "flip_a_byte", "other_key"])
def test_a_corrupt_or_stale_entry_is_rebuilt_and_rewritten(cache, damage):
    built = OffsetSurface(_mesh(), 0.01)
    (path,) = cache.glob("*.npz")
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        path.write_bytes(bytes(data[: len(data) // 2]))
    elif damage == "garbage":
        path.write_bytes(b"not a cache entry")
    elif damage == "flip_a_byte":  # inside the face table's data: the checksum catches it
        data[len(data) // 3] ^= 0xFF
        path.write_bytes(bytes(data))
    else:  # an entry of another mesh under this mesh's name
        other = OffsetSurface(trimesh.creation.icosphere(subdivisions=2, radius=0.07), 0.01)
        del other
        (stranger,) = [p for p in cache.glob("*.npz") if p != path]
        path.write_bytes(stranger.read_bytes())
    key = path.stem
    assert table_cache.read_tables(key, np.asarray(built.mesh.vertices), np.asarray(built.mesh.faces)) is None
    rebuilt = OffsetSurface(_mesh(), 0.01)
    _same_surface(built, rebuilt)
    assert table_cache.read_tables(key, np.asarray(built.mesh.vertices), np.asarray(built.mesh.faces)) is not None


def test_an_entry_that_disagrees_with_the_mesh_is_not_used(cache):
    mesh = _mesh()
    OffsetSurface(mesh, 0.01)
    (path,) = cache.glob("*.npz")
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    assert table_cache.read_tables(path.stem, vertices, faces) is not None
    moved = vertices.copy()
    moved[faces[0, 0]] += 1e-3  # same key given, other corners: the face rows do not match
    assert table_cache.read_tables(path.stem, moved, faces) is None


def test_the_key_follows_the_content_and_the_purpose():
    mesh = _mesh()
    vertices, faces = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
    key = table_cache.mesh_key(vertices, faces, "tables")
    assert key == table_cache.mesh_key(vertices.copy(), faces.copy(), "tables")
    moved = vertices.copy()
    moved[0, 0] = np.nextafter(moved[0, 0], 1.0)
    assert key != table_cache.mesh_key(moved, faces, "tables")
    assert key != table_cache.mesh_key(vertices, faces, "repair")


def test_disabled_cache_reads_and_writes_nothing(cache, monkeypatch):
    monkeypatch.setenv(table_cache.DISABLE_VARIABLE, "1")
    OffsetSurface(_mesh(), 0.01)
    assert not cache.exists() or not any(cache.iterdir())


def test_small_meshes_are_not_cached_by_default(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPQP_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv(table_cache.DISABLE_VARIABLE, raising=False)
    OffsetSurface(_mesh(), 0.01)  # 320 faces < MIN_CACHED_FACES
    assert not (tmp_path / "offset_tables").exists()


def test_an_unwritable_cache_is_skipped(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would be")
    monkeypatch.setenv("GRASPQP_CACHE_DIR", str(blocker))
    monkeypatch.delenv(table_cache.DISABLE_VARIABLE, raising=False)
    monkeypatch.setattr(table_cache, "MIN_CACHED_FACES", 0)
    _same_surface(OffsetSurface(_mesh(), 0.01), OffsetSurface(_mesh(), 0.01))


def test_a_clean_scan_skips_the_repair_check_the_second_time(cache, monkeypatch):
    from graspqp.surfaces import load

    first = load_surface("mustard_bottle", 0.01)
    assert len(list(cache.glob("*.clean"))) == 1

    def refuse(*args, **kwargs):
        raise AssertionError("repaired again")

    monkeypatch.setattr(load, "repair_mesh", refuse)
    _forbid_building(monkeypatch)
    second = load_surface("mustard_bottle", 0.01)
    np.testing.assert_array_equal(first.mesh.vertices, second.mesh.vertices)
    np.testing.assert_array_equal(first.mesh.faces, second.mesh.faces)
    assert first.mesh.metadata.get("file_name") == second.mesh.metadata.get("file_name")
    _same_surface(first, second)


def test_a_mesh_that_needs_repairs_is_repaired_every_time(cache):
    mesh = _mesh()
    mesh.faces = np.vstack([mesh.faces, mesh.faces[:1]])  # a duplicate triangle: repaired, with a warning
    with pytest.warns(Warning):
        load_surface(mesh, 0.01)
    assert not list(cache.glob("*.clean"))


def test_the_folder_is_kept_under_its_budget_least_recently_used_first(cache, monkeypatch):
    import os
    import time

    first = OffsetSurface(_mesh(), 0.01)
    (oldest,) = cache.glob("*.npz")
    os.utime(oldest, (time.time() - 100, time.time() - 100))
    monkeypatch.setattr(table_cache, "MAX_CACHE_BYTES", oldest.stat().st_size + 1)
    OffsetSurface(trimesh.creation.icosphere(subdivisions=2, radius=0.07), 0.01)
    remaining = list(cache.glob("*.npz"))
    assert len(remaining) == 1 and remaining[0] != oldest  # the older entry went
    _same_surface(first, OffsetSurface(_mesh(), 0.01))  # and is rebuilt when needed
