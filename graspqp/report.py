"""Old home of the ``mesh-grasp`` JSON report, kept for one release: use :mod:`graspqp.app.report`.

``graspqp.report.validate_report`` (named in the README) and ``python -m graspqp.report``
still work.
"""

from __future__ import annotations

from .app.report import (
    SCHEMA_VERSION,
    SCHEMAS,
    STABILITY,
    AtomicOutputs,
    SchemaError,
    atomic_write,
    dump_report,
    jsonable,
    schema_markdown,
    validate_report,
)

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

if __name__ == "__main__":
    print(schema_markdown(), end="")
