"""The output files of a command (``--json``, ``--plot``): checked first, written last, together.

A command checks its output paths before it runs (a run is not wasted on an unwritable
path) and writes all its files at the end through :class:`~graspqp.app.writing.AtomicOutputs`:
either every file appears complete, or none does.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, TextIO

from .exits import EXIT_OUTPUT, CommandError

__all__ = ["check_output_paths", "write_outputs", "print_written"]


def check_output_paths(*paths: Path | None) -> None:
    """Raise CommandError (EXIT_OUTPUT) unless each path's directory exists and is writable."""
    for path in paths:
        if path is None:
            continue
        parent = path.parent if str(path.parent) else Path(".")
        if not parent.is_dir():
            raise CommandError(f"cannot write {path}: directory {parent} does not exist", EXIT_OUTPUT)
        if not os.access(parent, os.W_OK):
            raise CommandError(f"cannot write {path}: directory {parent} is not writable", EXIT_OUTPUT)


def write_outputs(json_path: Path | None, report: dict[str, Any] | None, plot_path: Path | None, draw: Callable[[Path], None] | None) -> None:
    """Write the report and the figure through temporary files, then move both into place."""
    from .writing import AtomicOutputs, dump_report

    if json_path is None and plot_path is None:
        return
    try:
        with AtomicOutputs() as outputs:
            if plot_path is not None and draw is not None:
                draw(outputs.reserve(plot_path))
            if json_path is not None and report is not None:
                outputs.reserve(json_path).write_text(dump_report(report), encoding="utf-8")
            outputs.commit()
    except OSError as error:
        raise CommandError(f"cannot write output: {error}", EXIT_OUTPUT) from None


def print_written(out: TextIO, json_path: Path | None, plot_path: Path | None = None) -> None:
    """``wrote report PATH`` and ``wrote figure PATH`` for the files written."""
    for label, path in (("report", json_path), ("figure", plot_path)):
        if path is not None:
            print(f"wrote {label} {path}", file=out)
