"""The building blocks of :mod:`graspqp.app.schema`: one JSON Schema node per kind of value.

Each returns a dict in the subset of JSON Schema that :func:`graspqp.app.report.validate_report`
checks and :func:`graspqp.app.report.schema_markdown` documents; ``nullable`` adds ``null``
to the node's types.
"""

from __future__ import annotations

from typing import Any

__all__ = ["number_node", "integer_node", "string_node", "boolean_node", "object_node", "array_node", "map_node", "vector3_node", "points_node"]


def number_node(description: str, nullable: bool = False, minimum: float | None = None) -> dict[str, Any]:
    node: dict[str, Any] = {"type": ["number", "null"] if nullable else "number", "description": description}
    if minimum is not None:
        node["minimum"] = minimum
    return node


def integer_node(description: str, nullable: bool = False, minimum: int | None = None) -> dict[str, Any]:
    node: dict[str, Any] = {"type": ["integer", "null"] if nullable else "integer", "description": description}
    if minimum is not None:
        node["minimum"] = minimum
    return node


def string_node(description: str, nullable: bool = False, enum: list[str] | None = None) -> dict[str, Any]:
    node: dict[str, Any] = {"type": ["string", "null"] if nullable else "string", "description": description}
    if enum is not None:
        node["enum"] = enum
    return node


def boolean_node(description: str, nullable: bool = False) -> dict[str, Any]:
    return {"type": ["boolean", "null"] if nullable else "boolean", "description": description}


def object_node(description: str, properties: dict[str, Any], nullable: bool = False, required: list[str] | None = None) -> dict[str, Any]:
    return {
        "type": ["object", "null"] if nullable else "object",
        "description": description,
        "required": list(properties) if required is None else required,
        "properties": properties,
    }


def array_node(description: str, items: dict[str, Any], nullable: bool = False) -> dict[str, Any]:
    return {"type": ["array", "null"] if nullable else "array", "description": description, "items": items}


def map_node(description: str, values: dict[str, Any]) -> dict[str, Any]:
    """An object keyed by names that vary (problem sets, grasp sets), each value as ``values``."""
    return {"type": "object", "description": description, "additionalProperties": values}


def vector3_node(description: str) -> dict[str, Any]:
    return array_node(description, {"type": "number", "description": "coordinate"})


def points_node(description: str) -> dict[str, Any]:
    return array_node(description, vector3_node("[x, y, z]"))
