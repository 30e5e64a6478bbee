"""Writing reports: strict JSON text, and output files that appear complete or not at all.

Conventions: SI units (metres); arrays of points are lists of ``[x, y, z]``; a number that
is not finite (an LP margin of −inf when no equilibrium exists) is written as ``null``,
so every report is strict JSON (``allow_nan=False``).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Mapping

import numpy as np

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


def _default_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _temporary_beside(path: Path) -> Path:
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    return Path(name)


class AtomicOutputs:
    """Output files that appear together, complete, or not at all.

    ``reserve(path)`` returns a temporary path in the same directory (so the final
    ``os.replace`` is atomic on one file system); write there. ``commit()`` moves every
    temporary file to its destination; leaving the ``with`` block without committing (an
    error, Ctrl-C) deletes them, so a failed run leaves no partial output behind.
    """

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path]] = []

    def reserve(self, path: str | os.PathLike[str]) -> Path:
        destination = Path(path)
        temporary = _temporary_beside(destination)
        self._pending.append((temporary, destination))
        return temporary

    def commit(self) -> None:
        mode = _default_file_mode()
        for temporary, destination in self._pending:
            os.chmod(temporary, mode)  # mkstemp makes 0600 files; give the usual umask-based mode
            os.replace(temporary, destination)
        self._pending.clear()

    def discard(self) -> None:
        for temporary, _ in self._pending:
            try:
                temporary.unlink()
            except FileNotFoundError:
                pass
        self._pending.clear()

    def __enter__(self) -> "AtomicOutputs":
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self.discard()


def atomic_write(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace`` (never half-written)."""
    with AtomicOutputs() as outputs:
        temporary = outputs.reserve(path)
        temporary.write_text(text, encoding="utf-8")
        outputs.commit()

