"""Writing reports: strict JSON text, and output files that appear complete or not at all.

Conventions: SI units (metres); arrays of points are lists of ``[x, y, z]``; a number that
is not finite (an LP margin of −inf when no equilibrium exists) is written as ``null``,
so every report is strict JSON (``allow_nan=False``).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..atomic import AtomicOutputs, atomic_write  # noqa: F401  (re-exported: the report writers use them)

__all__ = ["jsonable", "dump_report", "atomic_write", "AtomicOutputs"]


def jsonable(value: Any) -> Any:
    """``value`` with numpy arrays and scalars turned into lists and numbers, non-finite floats into None."""
    if isinstance(value, dict):
        return {str(key): jsonable(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(item) for item in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


def _format(value: Any, indent: int) -> str:
    # Objects and lists of containers are indented one item a line; lists of plain values
    # (a point, a residual history) stay on one line, so a report stays readable.
    pad, inner = " " * indent, " " * (indent + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(key)}: {_format(item, indent + 1)}" for key, item in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(value, list) and any(isinstance(item, (dict, list)) for item in value):
        items = [f"{inner}{_format(item, indent + 1)}" for item in value]
        return "[\n" + ",\n".join(items) + f"\n{pad}]"
    return json.dumps(value, allow_nan=False, separators=(", ", ": "))


def dump_report(report: Mapping[str, Any]) -> str:
    """The report as strict JSON text (no NaN or inf), with a final newline."""
    return _format(jsonable(report), 0) + "\n"
