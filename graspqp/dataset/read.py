"""Reading a dataset back: every row as one table, or the per-object summaries."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .._validate import as_path
from .errors import DatasetError
from .extras import require_pyarrow
from .schema import arrow_schema
from .store import DatasetStore


def read_dataset(root: str | Path) -> Any:
    """Every trial row of the dataset in ``root`` as one ``pyarrow.Table`` (objects sorted by id).

    Reads the partition files themselves (``object=<id>/part-0.parquet``), so the table has
    exactly the schema's columns (no extra ``object`` partition column).

    Raises:
        DatasetError: ``root`` holds no dataset.
    """
    pa = require_pyarrow()
    store = DatasetStore(as_path(root, "root"))
    if store.read_manifest() is None:
        raise DatasetError(f"{root} holds no graspqp dataset (no _manifest.json)", str(root))
    files = [str(store.partition_path(object_id)) for object_id, _ in store.partitions()]
    if not files:
        return arrow_schema().empty_table()
    return pa.concat_tables(pa.parquet.read_table(path, schema=arrow_schema()) for path in files)


def read_summaries(root: str | Path) -> list[dict[str, Any]]:
    """The per-object summaries of the manifest of ``root``.

    Raises:
        DatasetError: ``root`` holds no dataset.
    """
    manifest = DatasetStore(as_path(root, "root")).read_manifest()
    if manifest is None:
        raise DatasetError(f"{root} holds no graspqp dataset (no _manifest.json)", str(root))
    return list(manifest.get("objects", []))

