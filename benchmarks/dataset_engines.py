"""The engines phase of ``benchmarks/dataset.py``: the local pool with 1 and 2 workers, and a
local 2-CPU Ray cluster against the 2-worker pool, alternating, on the same work.

Per hand: the pool with 1 worker once, then ``rounds`` rounds of the 2-worker pool and a Ray
run (a fresh local cluster each time, ``start_local_cluster``: loopback only; its start-up
timed apart, its listening addresses recorded), the order swapped every round so that a drift
of the machine's load falls on both. Per run:

- wall time; busy time, the workers' seconds in chunks (the rows' ``time_trial_s``, loads
  excluded) and its share of workers × wall; the object loads (the manifest's ``loads``: a
  worker keeps the last object it loaded);
- CPU time of everything the engine ran: the pool's driver and workers
  (``getrusage``), or Ray's driver, workers and system processes (GCS, raylet, agents: every
  descendant of the driver, from ``/proc/<pid>/stat``), the latter apart as ``system_cpu``.

The Ray overhead is the median over rounds of Ray's wall / the pool's wall − 1 (target
≤ 10 %); its CPU counterpart, Ray's CPU / the pool's − 1, does not depend on the share of a
shared machine the run got, so a wall overhead without a CPU overhead is the machine, not Ray.
"""

from __future__ import annotations

import os
import statistics
import threading
import time
from pathlib import Path
from typing import Any

from graspqp.dataset import TIMING_COLUMNS, DatasetSettings, EngineOptions, read_dataset, run_dataset
from graspqp.dataset.engines.ray_engine import start_local_cluster
from graspqp.dataset.faults import descendants
from graspqp.dataset.listeners import is_loopback, tree_listeners

#: Command-line names of Ray's processes that are not task workers (``ray::<task>``, ``ray::IDLE``).
RAY_SYSTEM_WORKERS = ("ray::DashboardAgent", "ray::RuntimeEnvAgent")


def load() -> list[float]:
    return [round(value, 2) for value in os.getloadavg()]


def cpu_seconds() -> float:
    """User + system CPU of this process and of its reaped children (the pool's workers, once shut down)."""
    import resource

    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def cluster_cpu() -> dict[str, float]:
    """CPU seconds so far of this process's live descendants (a local Ray cluster): its task workers and the rest."""
    tick = os.sysconf("SC_CLK_TCK")
    totals = {"workers": 0.0, "system": 0.0}
    for pid in descendants(os.getpid()):
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            command = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
        except (OSError, IndexError):
            continue
        worker = command.startswith("ray::") and not command.startswith(RAY_SYSTEM_WORKERS)
        totals["workers" if worker else "system"] += (int(fields[11]) + int(fields[12])) / tick
    return totals


def timed(inputs: list[str], out: Path, settings: DatasetSettings, options: EngineOptions, label: str) -> dict[str, Any]:
    """One run: wall, busy and CPU time (see the module docstring)."""
    before, cpu = load(), cpu_seconds()
    ray_before = cluster_cpu() if options.engine == "ray" else None
    report = run_dataset(inputs, out, settings, options)
    cpu = cpu_seconds() - cpu
    system = None
    if ray_before is not None:
        ray_after = cluster_cpu()
        system = ray_after["system"] - ray_before["system"]
        cpu += ray_after["workers"] - ray_before["workers"] + system
    workers = options.workers or 2
    busy = sum(read_dataset(out).column("time_trial_s").to_pylist())
    utilisation = busy / (workers * report.wall_time)
    loads = sum(summary.get("loads", 0) for summary in report.summaries)
    print(f"  {label}: {report.wall_time:.1f} s, {report.rows} rows, {report.grasps_per_second:.2f} grasps/s, "
          f"busy {busy / workers:.1f} s per worker ({utilisation:.0%}), {loads} loads, CPU {cpu:.1f} s"
          + ("" if system is None else f" (Ray's system processes {system:.1f} s)"), flush=True)
    return {"label": label, "options": options.to_dict(), "status": report.status, "wall_time": report.wall_time,
            "cpu_time": cpu, "system_cpu": system, "busy_time": busy, "busy_per_worker": busy / workers, "loads": loads,
            "utilisation": utilisation, "rows": report.rows, "grasps_per_second": report.grasps_per_second,
            "load_before": before, "load_after": load()}


def rows_of(root: Path) -> list[dict[str, Any]]:
    table = read_dataset(root).drop_columns(list(TIMING_COLUMNS))
    return sorted(table.to_pylist(), key=lambda row: (row["object_id"], row["trial"]))


def _watch_listeners(found: set[str], stop: threading.Event) -> None:
    """Every listening address of this process tree (the driver, the Ray cluster) until ``stop``."""
    while not stop.is_set():
        found.update(address for _, address in tree_listeners())
        stop.wait(0.5)


def ray_run(inputs: list[str], out: Path, settings: DatasetSettings, label: str, listeners: set[str]) -> dict[str, Any]:
    """A run on a fresh local 2-CPU cluster (its start-up apart, in ``ray_startup``); adds its listening addresses."""
    began = time.perf_counter()
    ray = start_local_cluster(2)
    startup = time.perf_counter() - began
    watching = threading.Event()
    watcher = threading.Thread(target=_watch_listeners, args=(listeners, watching), daemon=True)
    watcher.start()
    try:
        run = timed(inputs, out, settings, EngineOptions(engine="ray"), label)
    finally:
        watching.set()
        watcher.join()
        ray.shutdown()
    return {**run, "ray_startup": startup}


def engines(inputs: list[str], settings: DatasetSettings, scratch: Path, rounds: int = 2) -> dict[str, Any]:
    """The pool with 1 worker, then ``rounds`` alternating rounds of the 2-worker pool and Ray."""
    hand = settings.hand
    runs = [timed(inputs, scratch / f"{hand}-local1", settings, EngineOptions(workers=1), "local, 1 worker")]
    listeners: set[str] = set()
    pools: list[dict[str, Any]] = []
    rays: list[dict[str, Any]] = []
    for index in range(rounds):
        engines_in_order = ("local2", "ray") if index % 2 == 0 else ("ray", "local2")  # swapped every round
        for name in engines_in_order:
            out, label = scratch / f"{hand}-{name}-{index}", f"round {index + 1}"
            if name == "ray":
                rays.append(ray_run(inputs, out, settings, f"ray, 2 CPUs ({label})", listeners))
            else:
                pools.append(timed(inputs, out, settings, EngineOptions(workers=2), f"local, 2 workers ({label})"))
            runs.append((rays if name == "ray" else pools)[-1])
    reference = rows_of(scratch / f"{hand}-local1")
    wall_ratios = [r["wall_time"] / p["wall_time"] for p, r in zip(pools, rays)]
    cpu_ratios = [r["cpu_time"] / p["cpu_time"] for p, r in zip(pools, rays)]
    pool_wall = statistics.median(p["wall_time"] for p in pools)
    return {
        "settings": settings.to_dict(),
        "rounds": rounds,
        "runs": runs,
        "ray_startup": statistics.median(r["ray_startup"] for r in rays),
        "scaling_1_to_2": runs[0]["wall_time"] / pool_wall,
        "cpu_2_over_1": statistics.median(p["cpu_time"] for p in pools) / runs[0]["cpu_time"],
        "ray_overhead": statistics.median(wall_ratios) - 1.0,
        "ray_overheads": [ratio - 1.0 for ratio in wall_ratios],
        "ray_cpu_overhead": statistics.median(cpu_ratios) - 1.0,
        "ray_system_cpu_share": statistics.median(r["system_cpu"] / r["cpu_time"] for r in rays),
        "identical_rows": all(rows_of(scratch / f"{hand}-{name}-{index}") == reference
                              for name in ("local2", "ray") for index in range(rounds)),
        "ray_listeners": sorted(listeners),
        "ray_non_loopback": sorted(address for address in listeners if not is_loopback(address)),
    }


def engines_markdown(data: dict[str, Any], which: str) -> list[str]:
    lines = ["", f"Engines on the same work: {data['objects']} scans ({which}), {data['trials']} trials each, "
             f"at most {data['max_steps']} steps, fingertip radius 0.01 m; the pool with 1 worker, then rounds of the "
             "2-worker pool and a local 2-CPU Ray cluster (started before each Ray run, listening on loopback only), "
             "alternating (order swapped every round). Busy: the workers' seconds in chunks (loads excluded); CPU: "
             "everything the engine ran (Ray: driver, workers and system processes, the latter in brackets):", "",
             "| hand | engine | wall (s) | CPU (s) | busy per worker (s, share of wall) | object loads | rows | grasps/s | "
             "load before → after |", "|---|---|---|---|---|---|---|---|---|"]
    for hand, section in data["hands"].items():
        for run in section["runs"]:
            cpu = "-" if run.get("cpu_time") is None else f"{run['cpu_time']:.1f}"
            if run.get("system_cpu") is not None:
                cpu += f" ({run['system_cpu']:.1f})"
            per_worker = run.get("busy_per_worker", run["busy_time"] / (run["options"]["workers"] or 2))
            lines.append(f"| {hand} | {run['label']} | {run['wall_time']:.1f} | {cpu} | {per_worker:.1f} "
                         f"({run['utilisation']:.0%}) | {run.get('loads', '-')} | {run['rows']} | {run['grasps_per_second']:.2f} | "
                         f"{run['load_before'][0]} → {run['load_after'][0]} |")
    lines += ["", "| hand | scaling 1 → 2 workers (target ≥ 1.8×) | CPU time 2 workers / 1 | Ray overhead vs 2-worker pool, "
              "wall, median (per round) (target ≤ 10 %) | Ray overhead, CPU | Ray system processes' share of its CPU | "
              "Ray cluster start (s, not in the overhead) | same rows on all | Ray listening addresses |",
              "|---|---|---|---|---|---|---|---|---|"]
    for hand, section in data["hands"].items():
        others = section["ray_non_loopback"]
        listening = (f"{len(section['ray_listeners'])}, all loopback" if not others else f"NOT loopback: {', '.join(others)}")
        rounds = ", ".join(f"{value:+.1%}" for value in section.get("ray_overheads", [section["ray_overhead"]]))
        cpu_overhead = section.get("ray_cpu_overhead")
        system = section.get("ray_system_cpu_share")
        lines.append(f"| {hand} | {section['scaling_1_to_2']:.2f}× | {section['cpu_2_over_1']:.3f} | "
                     f"{section['ray_overhead']:+.1%} ({rounds}) | {'-' if cpu_overhead is None else f'{cpu_overhead:+.1%}'} | "
                     f"{'-' if system is None else f'{system:.1%}'} | {section['ray_startup']:.1f} | "
                     f"{'yes' if section['identical_rows'] else 'NO'} | {listening} |")
    return lines
