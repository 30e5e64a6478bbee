"""The distributed engine: one Ray task per unit, on a local or an existing Ray cluster.

Without ``address`` a local cluster of ``workers`` CPUs is started for the run (and shut
down after), listening on loopback (127.0.0.1) only, its workers at the driver's niceness
(:func:`start_local_cluster`); with it
the run joins that cluster (every node needs graspqp installed and the
mesh paths readable). When this process is already connected (``ray.init`` was called),
that connection is used and left open. Each task takes one CPU and is retried
``retries`` times (Ray's ``max_retries``) when its worker dies; at most twice as many tasks
as the cluster has CPUs are in flight, so the driver's memory does not grow with the number
of objects. Tasks are submitted longest expected first, as the local engine runs them
(:class:`~graspqp.dataset.schedule.UnitSchedule`); Ray manages its own worker processes
(``recycle_after`` and ``max_worker_mib`` are the local engine's).
"""

from __future__ import annotations

import contextlib
import os
from typing import Any, Iterator, Sequence

from ..extras import require_ray
from ..schedule import OPEN_PER_WORKER, UnitSchedule
from ..worker import UnitFailure, UnitResult, WorkUnit, run_unit
from . import EngineOptions


#: Ray's switch between a node that serves a cluster and one that serves this machine alone.
#: Set to "0" a node advertises and binds 127.0.0.1 only, as Ray does on macOS and Windows
#: (``ray._private.services.get_node_ip_address``). Otherwise Ray (2.61 measured) finds the
#: machine's interface address by routing towards 8.8.8.8 and listens on it and on every
#: interface, even with ``ray.init(_node_ip_address="127.0.0.1")`` or RAY_NODE_IP_ADDRESS
#: (a loopback node address is "resolved" to the interface's).
SINGLE_MACHINE_VARIABLE = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"

#: Ray's niceness increment of its task workers over the raylet (Ray's default: 15). A local
#: cluster started here sets it to "0" (unless the variable is already set), so that its
#: workers keep the driver's niceness as the local engine's workers do: at +15 they lose the
#: CPU to every other process of a shared machine, and the same work takes longer on Ray.
WORKER_NICENESS_VARIABLE = "RAY_worker_niceness"


@contextlib.contextmanager
def loopback_only() -> Iterator[None]:
    """While inside, a Ray node started by this process binds and advertises 127.0.0.1 only.

    Ray reads :data:`SINGLE_MACHINE_VARIABLE` into ``ray_constants.ENABLE_RAY_CLUSTER`` when it
    is imported, and the node's processes (GCS, raylet, workers) inherit the environment when
    they start; both are set here and restored after, so that a later ``ray.init(address=)``
    in this process joins clusters as usual.
    """
    from ray._private import ray_constants  # the flag Ray read at import; public knob: the variable

    saved_flag = getattr(ray_constants, "ENABLE_RAY_CLUSTER", None)
    ray_constants.ENABLE_RAY_CLUSTER = False
    try:
        with environment({SINGLE_MACHINE_VARIABLE: "0"}):
            yield
    finally:
        if saved_flag is not None:
            ray_constants.ENABLE_RAY_CLUSTER = saved_flag


@contextlib.contextmanager
def environment(values: dict[str, str]) -> Iterator[None]:
    """While inside, ``os.environ`` holds ``values`` (what a Ray node started inside inherits); restored after."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def start_local_cluster(cpus: int | None = None) -> Any:
    """``ray.init`` a local cluster of ``cpus`` CPUs (None: all) listening on 127.0.0.1 only; return ``ray``.

    No dashboard, workers' output not forwarded, workers at the driver's niceness
    (:data:`WORKER_NICENESS_VARIABLE`). Stop it with ``ray.shutdown()``.
    """
    ray = require_ray()
    niceness = {WORKER_NICENESS_VARIABLE: os.environ.get(WORKER_NICENESS_VARIABLE, "0")}
    with loopback_only(), environment(niceness):
        ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
    return ray


def _connect(ray: Any, options: EngineOptions) -> bool:
    """Connect to Ray unless already connected; True when this call started the connection."""
    if ray.is_initialized():
        return False
    if options.address is not None:
        ray.init(address=options.address, log_to_driver=False)
    else:
        start_local_cluster(options.workers or None)
    return True


def run_on_ray(units: Sequence[WorkUnit], options: EngineOptions) -> Iterator[UnitResult | UnitFailure]:
    """Yield each unit's outcome as its task completes."""
    ray = require_ray()
    started = _connect(ray, options)
    in_flight: dict[Any, WorkUnit] = {}
    try:
        task = ray.remote(run_unit).options(num_cpus=1, max_retries=options.retries)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        window = max(2, 2 * cpus)
        schedule = UnitSchedule(units, balance=cpus > 1, open_objects=OPEN_PER_WORKER * cpus)
        while True:
            while len(in_flight) < window:
                unit = schedule.next_unit()
                if unit is None:
                    break
                in_flight[task.remote(unit)] = unit
            if not in_flight:
                return
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            unit = in_flight.pop(ready[0])
            try:
                result = ray.get(ready[0])
            except ray.exceptions.RayError as error:  # the task raised, or its worker died retries + 1 times
                yield UnitFailure(unit, " ".join(f"{type(error).__name__}: {error}".split())[:2000])
                continue
            schedule.record(result)
            yield result
    finally:
        for reference in in_flight:  # interrupted: no one will write these
            ray.cancel(reference, force=True)
        if started:
            ray.shutdown()
