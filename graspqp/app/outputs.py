"""The output files of a command (``--json``, ``--plot``): checked first, written last, together.

A command checks its output paths before it runs (a run is not wasted on an unwritable
path) and writes all its files at the end through :class:`~graspqp.app.writing.AtomicOutputs`:
either every file appears complete, or none does.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, Sequence, TextIO

from .exits import EXIT_OUTPUT, EXIT_USAGE, CommandError
from .interrupts import raise_if_signalled

__all__ = ["check_output_paths", "refuse_clashes", "write_outputs", "print_written"]


def _same_file(first: Path, second: Path) -> bool:
    """Whether two spellings name one file (resolved symlinks, relative or absolute, hard links)."""
    if os.path.realpath(first) == os.path.realpath(second):
        return True
    try:
        return os.path.samefile(first, second)
    except OSError:  # one does not exist (yet): different files
        return False


def refuse_clashes(outputs: Sequence[Path | None], inputs: Sequence[Path | str | None]) -> None:
    """Raise CommandError (EXIT_USAGE) if an output is one of the inputs or two outputs are one file.

    Writing the report over the mesh it was computed from (or over ``--points-json``'s input,
    or validate's REPORT) would destroy the input; ``--json`` equal to ``--plot`` would
    leave only one of them. Paths are compared resolved, so any spelling is caught; an
    input that is not a file (a bundled mesh name, an analytic spec) clashes with nothing.
    """
    given = [path for path in outputs if path is not None]
    for index, path in enumerate(given):
        for source in inputs:
            if source is not None and os.path.exists(source) and _same_file(path, Path(source)):
                raise CommandError(f"refusing to write {path}: it is the input {source}", EXIT_USAGE)
        for other in given[index + 1:]:
            if _same_file(path, other):
                raise CommandError(f"refusing to write {path} and {other}: they are one file", EXIT_USAGE)


def check_output_paths(*paths: Path | None, inputs: Sequence[Path | str | None] = ()) -> None:
    """Raise CommandError unless each path can be written and is none of ``inputs``.

    EXIT_USAGE for an output that is an input or another output (:func:`refuse_clashes`);
    EXIT_OUTPUT for a name longer than NAME_MAX bytes or a directory that is missing or
    not writable.
    """
    from ..atomic import resolved_destination

    refuse_clashes(paths, inputs)
    for path in paths:
        if path is None:
            continue
        try:
            resolved_destination(path)
        except OSError:
            raise CommandError(f"cannot write {str(path)[:60]}...: file name too long", EXIT_OUTPUT) from None
        parent = path.parent if str(path.parent) else Path(".")
        if not os.path.isdir(parent):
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
            raise_if_signalled()  # Ctrl-C swallowed earlier (by a third-party import): write nothing
            outputs.commit()
    except OSError as error:
        reason = error.strerror or str(error)
        where = f" {error.filename}" if error.filename else ""
        raise CommandError(f"cannot write output{where}: {reason}", EXIT_OUTPUT) from None


def print_written(out: TextIO, json_path: Path | None, plot_path: Path | None = None) -> None:
    """``wrote report PATH`` and ``wrote figure PATH`` for the files written."""
    for label, path in (("report", json_path), ("figure", plot_path)):
        if path is not None:
            print(f"wrote {label} {path}", file=out)
