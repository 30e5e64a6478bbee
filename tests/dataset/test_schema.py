"""The Parquet schema: every written file matches it, a wrong one is named, docs/dataset.md shows it."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pytest

from graspqp.dataset import COLUMNS, DatasetError, arrow_schema, check_schema, schema_markdown
from graspqp.dataset.store import DatasetStore

DOCS = Path(__file__).resolve().parents[2] / "docs" / "dataset.md"


def test_every_partition_matches_the_schema_skipped_objects_too(reference: Path) -> None:
    partitions = list(DatasetStore(reference).partitions())
    assert len(partitions) == 5
    for object_id, _ in partitions:
        check_schema(DatasetStore(reference).partition_path(object_id))


def test_a_table_that_differs_is_refused_with_every_difference_named() -> None:
    schema = arrow_schema().remove(0).set(0, pa.field("mesh_sha256", pa.int64()))
    schema = schema.append(pa.field("colour", pa.string()))
    with pytest.raises(DatasetError) as raised:
        check_schema(schema)
    message = str(raised.value)
    assert "missing column 'object_id'" in message and "unexpected column 'colour'" in message
    assert "'mesh_sha256' is int64, expected string" in message


def test_the_documentation_shows_every_column() -> None:
    assert schema_markdown() in DOCS.read_text(encoding="utf-8")
    assert len(schema_markdown().splitlines()) == len(COLUMNS) + 2


def test_the_status_column_names_every_refinement_status() -> None:
    from graspqp.dataset.schema import COLUMNS
    from graspqp.refinement.outcomes import STATUSES

    description = next(column.description for column in COLUMNS if column.name == "status")
    assert [status for status in STATUSES if status not in description] == []
