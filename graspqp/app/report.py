"""The JSON report of ``mesh-grasp``: its schema, its validator, and its atomic writer.

Every report is one JSON object with ``schema_version`` (an integer, :data:`SCHEMA_VERSION`)
and ``command`` ("refine", "check", "solvers", "bench" or "validate"); the rest depends on the command
and is described, field by field, by :data:`SCHEMAS` (:mod:`graspqp.app.schema`).
``docs/json_schema.md`` is generated from it (:func:`schema_markdown`) and a test keeps the
two equal, so the documentation cannot drift from what is written.

Stability: see :data:`STABILITY`.

Conventions: SI units (metres); arrays of points are lists of ``[x, y, z]``; a number that
is not finite (an LP margin of −inf when no equilibrium exists) is written as ``null``,
so every report is strict JSON (``allow_nan=False``); writing is :mod:`graspqp.app.writing`.
"""

from __future__ import annotations

import math
from typing import Any, Iterator, Mapping

from .schema import SCHEMA_VERSION, SCHEMAS, STABILITY
from .writing import AtomicOutputs, atomic_write, dump_report, jsonable

__all__ = [
    "SCHEMA_VERSION",
    "SCHEMAS",
    "STABILITY",
    "SchemaError",
    "jsonable",
    "schema_markdown",
    "validate_report",
    "dump_report",
    "atomic_write",
    "AtomicOutputs",
]


class SchemaError(ValueError):
    """A report does not match :data:`SCHEMAS` (the message gives the JSON path)."""


# --------------------------------------------------------------------------- validation

_TYPE_CHECKS = {
    "object": lambda value: isinstance(value, dict),
    "array": lambda value: isinstance(value, list),
    "string": lambda value: isinstance(value, str),
    "boolean": lambda value: isinstance(value, bool),
    "integer": lambda value: isinstance(value, int) and not isinstance(value, bool),
    "number": lambda value: isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value),
    "null": lambda value: value is None,
}


def _validate(value: Any, schema: Mapping[str, Any], path: str) -> None:
    kinds = schema.get("type")
    if kinds is not None:
        kinds = [kinds] if isinstance(kinds, str) else kinds
        if not any(_TYPE_CHECKS[kind](value) for kind in kinds):
            raise SchemaError(f"{path}: expected {' or '.join(kinds)}, got {type(value).__name__} {value!r:.60}")
    if value is None:
        return
    if "enum" in schema and value not in schema["enum"]:
        raise SchemaError(f"{path}: {value!r} is not one of {schema['enum']}")
    if "minimum" in schema and value < schema["minimum"]:
        raise SchemaError(f"{path}: {value!r} is below the minimum {schema['minimum']}")
    if isinstance(value, dict):
        for key in schema.get("required", ()):
            if key not in value:
                raise SchemaError(f"{path}: missing required field {key!r}")
        for key, child in schema.get("properties", {}).items():
            if key in value:
                _validate(value[key], child, f"{path}.{key}")
        if "additionalProperties" in schema:  # a map: every value not named in properties
            for key, item in value.items():
                if key not in schema.get("properties", {}):
                    _validate(item, schema["additionalProperties"], f"{path}.{key}")
    if isinstance(value, list) and "items" in schema:
        for index, item in enumerate(value):
            _validate(item, schema["items"], f"{path}[{index}]")


def validate_report(report: Any) -> None:
    """Raise :class:`SchemaError` unless ``report`` (parsed JSON) matches its command's schema."""
    if not isinstance(report, dict):
        raise SchemaError(f"$: a report is a JSON object, got {type(report).__name__}")
    if report.get("schema_version") != SCHEMA_VERSION:
        raise SchemaError(f"$.schema_version: expected {SCHEMA_VERSION}, got {report.get('schema_version')!r}")
    command = report.get("command")
    if command not in SCHEMAS:
        raise SchemaError(f"$.command: expected one of {sorted(SCHEMAS)}, got {command!r}")
    _validate(report, SCHEMAS[command], "$")


# --------------------------------------------------------------------------- documentation


def _rows(schema: Mapping[str, Any], path: str) -> Iterator[tuple[str, str, str]]:
    kinds = schema.get("type", "any")
    kinds = [kinds] if isinstance(kinds, str) else list(kinds)
    kind = " or ".join(kinds)
    description = schema.get("description", "")
    if "enum" in schema:
        description += " One of: " + ", ".join(f"`{value}`" for value in schema["enum"]) + "."
    if "items" in schema and schema["items"].get("type") != "object":
        inner = schema["items"]
        while "items" in inner:
            kind += " of array"
            inner = inner["items"]
        kind += f" of {inner.get('type', 'any')}"
    yield path, kind, description
    if "items" in schema and schema["items"].get("type") == "object":
        yield from _rows_of_properties(schema["items"], f"{path}[]")
    if "additionalProperties" in schema:
        yield from _rows(schema["additionalProperties"], f"{path}.<name>")
    yield from _rows_of_properties(schema, path)


def _rows_of_properties(schema: Mapping[str, Any], path: str) -> Iterator[tuple[str, str, str]]:
    for key, child in schema.get("properties", {}).items():
        yield from _rows(child, f"{path}.{key}" if path else key)


def schema_markdown() -> str:
    """The field tables of every command's report, as Markdown (``docs/json_schema.md``)."""
    parts = [
        "# The `mesh-grasp --json` report",
        "",
        "<!-- Generated by `python -m graspqp.app.report > docs/json_schema.md`; edit graspqp/app/schema.py, schema_bench.py and schema_validate.py, not this file. -->",
        "",
        f"Schema version **{SCHEMA_VERSION}**. {STABILITY}",
        "",
        "Every report is one JSON object with `schema_version` and `command`. SI units (metres); "
        "points are `[x, y, z]` lists; non-finite numbers are written as `null`, so the file is strict JSON. "
        "The file is written atomically: it is either absent or complete. "
        "`graspqp.app.report.validate_report(json.load(f))` checks a report against this schema. "
        "In a field name, `<name>` stands for each key of a map (a problem set's name, say).",
        "",
    ]
    for command, schema in SCHEMAS.items():
        parts += [f"## `mesh-grasp {command}`", "", schema["description"], "", "| field | type | meaning |", "|---|---|---|"]
        for path, kind, description in _rows_of_properties(schema, ""):
            escaped = description.replace("|", "\\|")
            parts.append(f"| `{path}` | {kind} | {escaped} |")
        parts.append("")
    return "\n".join(parts)


if __name__ == "__main__":
    print(schema_markdown(), end="")
