"""Where the units run: ``local`` (a process pool on this machine) or ``ray`` (a Ray cluster).

Both take the same :class:`~graspqp.dataset.worker.WorkUnit` list and yield one
:class:`~graspqp.dataset.worker.UnitResult` (or :class:`~graspqp.dataset.worker.UnitFailure`)
per unit as it completes, in any order; the rows depend on the units only, so any engine
and worker count give the same dataset.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Sequence

from ...ranges import as_positive
from ...errors import InvalidInputError, UnknownNameError
from ..worker import UnitFailure, UnitResult, WorkUnit

ENGINES = ("local", "ray")
TASKS = ("object", "chunk")
MAX_WORKERS = 1024
"""Most worker processes (or Ray CPUs) asked for."""
MAX_RETRIES = 100
"""Most re-runs of a unit whose worker died."""
MAX_RECYCLE_AFTER = 10**6
"""Most units a local worker may be asked to run before it is replaced."""
MAX_WORKER_MIB = 10.0**7
"""Largest peak RSS bound of a local worker (MiB)."""
DEFAULT_RECYCLE_AFTER = 100
"""Units a local worker runs before a fresh process replaces it (EngineOptions.recycle_after)."""


@dataclass(frozen=True)
class EngineOptions:
    """How to run the units (none of this changes a row).

    Attributes:
        engine: "local" or "ray".
        workers: local: pool processes (0: in this process; None: one per CPU; at most
            MAX_WORKERS = 1024); ray: the CPUs of the local cluster it starts (None: all;
            ignored with ``address``).
        address: ray only: join this running cluster ("auto", "ray://head:10001").
        task: "chunk" (one task per chunk of trials, the default) or "object" (one per
            object). Chunks balance objects of unequal cost across workers (with more than one
            worker they run longest expected first, :mod:`graspqp.dataset.schedule`).
        retries: re-runs of a unit whose worker died (local: on a fresh worker; ray: the
            task's ``max_retries``), 0 ... MAX_RETRIES = 100.
        recycle_after: local: a worker that has run this many units is replaced by a fresh
            process (between two units; None: never), 1 ... MAX_RECYCLE_AFTER. Default
            DEFAULT_RECYCLE_AFTER = 100: a long-lived worker's peak resident set grows with
            the units it runs (2 trials per YCB scan: 184 -> 227 MiB over 2 -> 32 units;
            203 MiB recycled every 10), while a fresh one costs its start (imports, a first
            load: 1-4 s), so recycling often slows small units down.
        max_worker_mib: local: a worker whose peak resident set has passed this many MiB is
            replaced after its unit (None: no bound), 1 ... MAX_WORKER_MIB.
    """

    engine: str = "local"
    workers: int | None = None
    address: str | None = None
    task: str = "chunk"
    retries: int = 2
    recycle_after: int | None = DEFAULT_RECYCLE_AFTER
    max_worker_mib: float | None = None

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise UnknownNameError("engine", self.engine, ENGINES)
        if self.task not in TASKS:
            raise UnknownNameError("task", self.task, TASKS)
        for name, value, low, high in (("workers", self.workers, 0, MAX_WORKERS), ("retries", self.retries, 0, MAX_RETRIES),
                                       ("recycle_after", self.recycle_after, 1, MAX_RECYCLE_AFTER)):
            if value is None and name != "retries":
                continue
            if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
                raise InvalidInputError(f"{name} must be an integer >= {low} and <= {high}, got {value!r}", name)
        if self.max_worker_mib is not None:
            as_positive(self.max_worker_mib, "max_worker_mib", high=MAX_WORKER_MIB)
            if self.max_worker_mib < 1.0:
                raise InvalidInputError(f"max_worker_mib must be >= 1 MiB, got {self.max_worker_mib!r}", "max_worker_mib")
        if self.address is not None and self.engine != "ray":
            raise InvalidInputError("address joins a Ray cluster: it needs engine 'ray'", "address")

    def to_dict(self) -> dict[str, object]:
        return {"engine": self.engine, "workers": self.workers, "address": self.address, "task": self.task,
                "retries": self.retries, "recycle_after": self.recycle_after, "max_worker_mib": self.max_worker_mib}


def execute(units: Sequence[WorkUnit], options: EngineOptions) -> Iterator[UnitResult | UnitFailure]:
    """Run ``units`` on the chosen engine, yielding each outcome as it completes."""
    if options.engine == "ray":
        from .ray_engine import run_on_ray

        return run_on_ray(units, options)
    from .local import run_locally

    return run_locally(units, options)
