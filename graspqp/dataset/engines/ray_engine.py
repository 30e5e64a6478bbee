"""The distributed engine: one Ray task per unit, on a local or an existing Ray cluster.

Without ``address`` a local cluster of ``workers`` CPUs is started for the run (and shut
down after); with it the run joins that cluster (every node needs graspqp installed and the
mesh paths readable). When this process is already connected (``ray.init`` was called),
that connection is used and left open. Each task takes one CPU and is retried
``retries`` times (Ray's ``max_retries``) when its worker dies; at most twice as many tasks
as the cluster has CPUs are in flight, so the driver's memory does not grow with the number
of objects.
"""

from __future__ import annotations

from typing import Any, Iterator, Sequence

from ..extras import require_ray
from ..worker import UnitFailure, UnitResult, WorkUnit, run_unit
from . import EngineOptions


def _connect(ray: Any, options: EngineOptions) -> bool:
    """Connect to Ray unless already connected; True when this call started the connection."""
    if ray.is_initialized():
        return False
    if options.address is not None:
        ray.init(address=options.address, log_to_driver=False)
    else:
        ray.init(num_cpus=options.workers or None, include_dashboard=False, log_to_driver=False)
    return True


def run_on_ray(units: Sequence[WorkUnit], options: EngineOptions) -> Iterator[UnitResult | UnitFailure]:
    """Yield each unit's outcome as its task completes."""
    ray = require_ray()
    started = _connect(ray, options)
    in_flight: dict[Any, WorkUnit] = {}
    try:
        task = ray.remote(run_unit).options(num_cpus=1, max_retries=options.retries)
        window = max(2, 2 * int(ray.cluster_resources().get("CPU", 1)))
        queue = iter(units)
        while True:
            while len(in_flight) < window:
                unit = next(queue, None)
                if unit is None:
                    break
                in_flight[task.remote(unit)] = unit
            if not in_flight:
                return
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            unit = in_flight.pop(ready[0])
            try:
                yield ray.get(ready[0])
            except ray.exceptions.RayError as error:  # the task raised, or its worker died retries + 1 times
                yield UnitFailure(unit, " ".join(f"{type(error).__name__}: {error}".split())[:2000])
    finally:
        for reference in in_flight:  # interrupted: no one will write these
            ray.cancel(reference, force=True)
        if started:
            ray.shutdown()
