"""A unit of work (one object, some chunks of its trials) and the function that runs it.

:func:`run_unit` is what every engine executes, in a pool process, a Ray task or in
process: a top-level function of picklable arguments (spawn-safe). Its answer depends on
the unit alone, never on where or when it runs.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import GraspQPError

if TYPE_CHECKING:  # annotations only: the engines (and so the parser's --help) import this module, numpy-free
    from .inputs import ObjectSpec
    from .settings import DatasetSettings
    from .trials import LoadedObject


@dataclass(frozen=True)
class WorkUnit:
    """Chunks of one object's trials, run in one task.

    Attributes:
        spec: the object.
        content_hash: its mesh's SHA-256 (as the driver read it), written on every row.
        settings: the run's settings.
        chunks: trial index ranges, each refined as one batch.
    """

    spec: ObjectSpec
    content_hash: str | None
    settings: DatasetSettings
    chunks: tuple[tuple[int, ...], ...]

    @property
    def trials(self) -> int:
        return sum(len(chunk) for chunk in self.chunks)


@dataclass
class UnitResult:
    """What a unit produced: its rows, or why the object was skipped (then ``table`` is None).

    Attributes:
        unit: the unit that ran.
        table: a ``pyarrow.Table`` of the unit's rows (:mod:`.schema`), or None.
        skipped: the reason the object cannot be used (its load error), or None.
        warnings: what loading the object warned about (repairs...).
        load_time: seconds to load the object in this task (0 when it was loaded already).
        loaded: whether this task loaded the object (False: this process had it from an
            earlier unit of the same object, mesh and settings).
        elapsed: seconds the unit took in its worker (load and trials); what the
            schedule learns an object's cost from (:mod:`.schedule`).
        worker_pid: the process that ran it.
    """

    unit: WorkUnit
    table: Any = None
    skipped: str | None = None
    warnings: tuple[str, ...] = ()
    load_time: float = 0.0
    loaded: bool = False
    elapsed: float = 0.0
    worker_pid: int = 0


@dataclass
class UnitFailure:
    """A unit that raised something other than a GraspQPError (after the engine's retries)."""

    unit: WorkUnit
    error: str


# One object kept loaded per process: a task per chunk often follows a chunk of the same
# object. The key is all that load_object reads (the spec: source, kind, scale; the mesh bytes'
# hash; the offset radius), so a changed mesh or setting never meets an old object. More than
# one would save few loads (simulated on measured runs of 16 scans x 50 trials on 2 workers:
# 43-59 loads of 80 units kept 1, 40-45 kept 4) for a worker's memory times the objects kept.
_cache: dict[tuple[Any, ...], LoadedObject] = {}


def _load(unit: WorkUnit) -> tuple[LoadedObject, bool]:
    """The unit's object, and whether this call loaded it (False: it was this process's already)."""
    from .trials import load_object

    key = (unit.spec, unit.content_hash, unit.settings.finger_radius)
    fresh = key not in _cache
    if fresh:
        _cache.clear()
        _cache[key] = load_object(unit.spec, unit.settings)
    return _cache[key], fresh


def run_unit(unit: WorkUnit) -> UnitResult:
    """Load the unit's object and refine its trials; an unusable object gives ``skipped``."""
    from .schema import rows_to_table
    from .trials import run_trials

    began = time.perf_counter()
    try:
        loaded, fresh = _load(unit)
    except GraspQPError as error:
        return UnitResult(unit, skipped=" ".join(f"{type(error).__name__}: {error}".split()),
                          elapsed=time.perf_counter() - began, worker_pid=os.getpid())
    rows = []
    for chunk in unit.chunks:
        rows += run_trials(loaded, unit.spec, unit.content_hash, unit.settings, chunk)
    return UnitResult(unit, rows_to_table(rows), warnings=tuple(loaded.warnings),
                      load_time=loaded.load_time if fresh else 0.0, loaded=fresh,
                      elapsed=time.perf_counter() - began, worker_pid=os.getpid())
