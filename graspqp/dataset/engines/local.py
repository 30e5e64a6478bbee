"""The embedded engine: a ``concurrent.futures`` process pool on this machine.

Processes are started with ``spawn`` (the same on every platform, and safe with the
threads of BLAS and FCL). Each watches its parent and exits if the driver is killed, so a
killed run leaves no orphans. When a worker dies (killed, out of memory), the pool breaks:
the units it had finished are kept, the others run again in a new pool, up to
``retries`` times; as every unit's rows depend on the unit alone, nothing is lost or
duplicated.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Iterator, Sequence

from ..worker import UnitFailure, UnitResult, WorkUnit, run_unit
from . import EngineOptions

#: Seconds between a worker's checks that its driver is still alive.
PARENT_POLL = 1.0


def _exit_with_parent(parent: int) -> None:
    while True:
        time.sleep(PARENT_POLL)
        if os.getppid() != parent:
            os._exit(1)


def watch_parent(parent: int) -> None:
    """Pool initializer: a daemon thread ends this worker once ``parent`` is gone."""
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True).start()


def _in_process(units: Sequence[WorkUnit]) -> Iterator[UnitResult | UnitFailure]:
    for unit in units:
        try:
            yield run_unit(unit)
        except Exception as error:  # a bug in one object must not stop the others
            yield UnitFailure(unit, f"{type(error).__name__}: {error}")


def _one_pool(pending: dict[int, WorkUnit], workers: int) -> Iterator[tuple[int, UnitResult | UnitFailure | None]]:
    """Run ``pending`` in one pool: (index, outcome), outcome None for a unit lost with a broken pool.

    At most ``2 × workers`` units are in flight, so the driver holds few results at a time.
    """
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(min(workers, len(pending)), mp_context=context, initializer=watch_parent,
                               initargs=(os.getpid(),))
    queue = iter(pending.items())
    futures: dict[Future, int] = {}
    broken = finished = False

    def refill() -> list[int]:
        """Submit units until 2 × workers are in flight; return those the broken pool refused."""
        nonlocal broken
        refused = []
        while not broken and len(futures) < 2 * workers:
            item = next(queue, None)
            if item is None:
                break
            try:
                futures[pool.submit(run_unit, item[1])] = item[0]
            except BrokenProcessPool:
                broken = True
                refused.append(item[0])
        return refused

    try:
        yield from ((index, None) for index in refill())
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for future in done:
                index = futures.pop(future)
                try:
                    yield index, future.result()
                except BrokenProcessPool:
                    broken = True
                    yield index, None
                except Exception as error:
                    yield index, UnitFailure(pending[index], f"{type(error).__name__}: {error}")
            yield from ((index, None) for index in refill())
        for index, _ in queue:  # never submitted: the pool broke first
            yield index, None
        finished = True
    finally:
        if not finished:
            # Interrupted (Ctrl-C, an error in the driver): stop the workers now rather than
            # let them finish units nobody will write. They are this driver's own children.
            for process in multiprocessing.active_children():
                process.terminate()
        pool.shutdown(wait=finished, cancel_futures=True)


def run_locally(units: Sequence[WorkUnit], options: EngineOptions) -> Iterator[UnitResult | UnitFailure]:
    """Yield each unit's outcome as it completes (see the module docstring)."""
    workers = (os.cpu_count() or 1) if options.workers is None else options.workers
    if workers == 0:
        yield from _in_process(units)
        return
    pending = dict(enumerate(units))
    for _ in range(options.retries + 1):
        if not pending:
            return
        lost: dict[int, WorkUnit] = {}
        for index, outcome in _one_pool(pending, workers):
            if outcome is None:
                lost[index] = pending[index]
            else:
                yield outcome
        pending = lost
    for unit in pending.values():
        yield UnitFailure(unit, f"a worker process died {options.retries + 1} times while this object was running")
