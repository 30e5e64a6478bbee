"""The JSON report: the validator, strict JSON, and the schema document generated from the schema."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspqp.app.report import SCHEMA_VERSION, SCHEMAS, SchemaError, dump_report, schema_markdown, validate_report

from .helpers import REPO


def test_validator_rejects_missing_fields_wrong_types_and_versions(ellipsoid_run) -> None:
    _, report, _ = ellipsoid_run
    broken = json.loads(dump_report(report))
    del broken["trials"][0]["final"]["closure"]["rank"]
    with pytest.raises(SchemaError, match=r"\$\.trials\[0\]\.final\.closure: missing required field 'rank'"):
        validate_report(broken)
    wrong = json.loads(dump_report(report))
    wrong["summary"]["converged"] = "2"
    with pytest.raises(SchemaError, match=r"\$\.summary\.converged: expected integer"):
        validate_report(wrong)
    future = dict(report, schema_version=SCHEMA_VERSION + 1)
    with pytest.raises(SchemaError, match="schema_version"):
        validate_report(future)


def test_reports_are_strict_json_without_nan() -> None:
    text = dump_report({"margin": float("-inf"), "values": np.array([1.0, np.nan]), "flag": np.bool_(True)})
    assert json.loads(text) == {"margin": None, "values": [1.0, None], "flag": True}


def test_the_schema_document_is_generated_from_the_schema() -> None:
    document = REPO / "docs" / "json_schema.md"
    assert document.read_text(encoding="utf-8") == schema_markdown(), (
        "docs/json_schema.md is stale: run python -m graspqp.app.report > docs/json_schema.md"
    )


def test_every_command_has_a_schema_and_a_section() -> None:
    assert list(SCHEMAS) == ["refine", "check", "solvers", "bench", "validate"]
    assert SCHEMAS["refine"]["properties"]["command"]["enum"] == list(SCHEMAS)
    document = schema_markdown()
    for command in SCHEMAS:
        assert f"## `mesh-grasp {command}`" in document
    assert "| `problem_sets.<name>.problems` | integer |" in document  # a map's values are documented
