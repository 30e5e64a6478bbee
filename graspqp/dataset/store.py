"""The dataset directory: hive partitions written atomically, the manifest, the lock.

Layout::

    OUT/_manifest.json                      settings, versions, per-object summary (manifest.py)
    OUT/object=<id>/part-0.parquet          every trial row of one object (schema.py)
    OUT/object=<id>/.part-0.parquet.*.tmp   a partition being written (never read)
    OUT/.lock                               held by the one driver writing OUT

A partition is written to a temporary file in its own directory, flushed to disk, then
renamed over ``part-0.parquet`` (atomic on one file system): a reader, or ``--resume`` after
a kill, sees a complete file or none. The object's summary is stored in the file's
key-value metadata (key ``graspqp.dataset``), so a partition describes itself; an object
whose mesh cannot be used gets a zero-row partition whose summary gives the reason.
Names starting with ``_`` or ``.`` are skipped by pyarrow, pandas and duckdb globs.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any, Iterator

from .errors import DatasetError
from .extras import require_pyarrow
from .trials import atomic_outputs, write_text_atomically

PARTITION_KEY = "object"
PARTITION_FILE = "part-0.parquet"
MANIFEST_FILE = "_manifest.json"
LOCK_FILE = ".lock"
METADATA_KEY = b"graspqp.dataset"


class DatasetStore:
    """Reads and writes one dataset directory."""

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)

    # ------------------------------------------------------------------ partitions

    def partition_path(self, object_id: str) -> Path:
        return self.root / f"{PARTITION_KEY}={object_id}" / PARTITION_FILE

    def write_partition(self, object_id: str, table: Any, summary: dict[str, Any]) -> Path:
        """Write ``table`` (with ``summary`` in its metadata) as the object's partition, atomically."""
        pa = require_pyarrow()
        path = self.partition_path(object_id)
        path.parent.mkdir(parents=True, exist_ok=True)
        table = table.replace_schema_metadata({METADATA_KEY: json.dumps(summary, allow_nan=False, default=str)})
        with atomic_outputs() as outputs:
            temporary = outputs.reserve(path)
            pa.parquet.write_table(table, temporary, compression="zstd")
            with open(temporary, "rb") as file:
                os.fsync(file.fileno())  # the rename must not land before the data
            outputs.commit()
        return path

    def partition_summary(self, object_id: str) -> dict[str, Any] | None:
        """The stored summary of a complete partition; None when absent, unreadable or incomplete."""
        return _summary_of(self.partition_path(object_id))

    def partitions(self) -> Iterator[tuple[str, dict[str, Any]]]:
        """(object id, summary) of every complete partition, sorted by id."""
        prefix = f"{PARTITION_KEY}="
        for folder in sorted(self.root.glob(prefix + "*")):
            summary = _summary_of(folder / PARTITION_FILE)
            if summary is not None:
                yield folder.name[len(prefix):], summary

    def clean_temporaries(self) -> int:
        """Delete partitions left half-written by a killed run; return how many."""
        stale = list(self.root.glob(f"{PARTITION_KEY}=*/.{PARTITION_FILE}.*.tmp")) + list(self.root.glob(f".{MANIFEST_FILE}.*.tmp"))
        for path in stale:
            path.unlink(missing_ok=True)
        return len(stale)

    # ------------------------------------------------------------------ manifest

    @property
    def manifest_path(self) -> Path:
        return self.root / MANIFEST_FILE

    def read_manifest(self) -> dict[str, Any] | None:
        """The manifest, or None when there is none.

        Raises:
            DatasetError: the manifest exists but is not valid JSON.
        """
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as error:
            raise DatasetError(f"cannot read {self.manifest_path}: {error}", str(self.manifest_path)) from None

    def write_manifest(self, manifest: dict[str, Any]) -> None:
        write_text_atomically(self.manifest_path, json.dumps(manifest, indent=2, allow_nan=False, default=str) + "\n")

    # ------------------------------------------------------------------ lock

    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        """Hold ``OUT/.lock`` for the run, so that two drivers never write one directory.

        Raises:
            DatasetError: another process holds it.
        """
        self.root.mkdir(parents=True, exist_ok=True)
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock, one driver per directory is up to the user
            yield
            return
        with open(self.root / LOCK_FILE, "a") as handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise DatasetError(f"another mesh-grasp dataset run is writing {self.root}", str(self.root)) from None
            try:
                yield
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)


def _summary_of(path: Path) -> dict[str, Any] | None:
    """A partition's summary if the file is a complete Parquet file holding the rows it says."""
    pa = require_pyarrow()
    try:
        metadata = pa.parquet.read_metadata(path)
    except (OSError, pa.ArrowException):
        return None
    raw = (metadata.metadata or {}).get(METADATA_KEY)
    if raw is None:
        return None
    try:
        summary = json.loads(raw)
    except ValueError:
        return None
    return summary if summary.get("rows") == metadata.num_rows else None
