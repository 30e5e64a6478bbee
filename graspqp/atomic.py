"""Output files that appear complete or not at all: a temporary beside the target, then ``os.replace``.

Used by every writer in graspqp (the command's reports and figures, dataset partitions and
manifests), so a failed or interrupted run never leaves a half-written file where a
complete one was expected.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["AtomicOutputs", "atomic_write"]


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

