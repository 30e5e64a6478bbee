"""Memory of a dataset run against the number of objects (part of ``benchmarks/dataset.py``).

The same few YCB scans repeated under different ids through a JSON manifest (4, 16, 64...
objects, few trials each), each count run as a real ``mesh-grasp dataset`` process with 2
workers; the peak resident set (``VmHWM`` in ``/proc/<pid>/status``, the kernel's own
high-water mark, polled until the process ends) of the driver and of every worker. Flat
means the driver's peak does not grow with the objects: rows go to disk object by object.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Sequence

from graspqp.dataset.faults import descendants, start_run

#: Seconds between two reads of the processes' high-water marks.
POLL = 0.1


def high_water_kib(pid: int) -> int | None:
    """The process's peak resident set in KiB (``VmHWM``), None once it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except (OSError, ValueError):
        return None
    return None


def write_manifest(scans: Sequence[str], count: int, path: Path) -> Path:
    """A JSON manifest of ``count`` objects cycling through ``scans``, ids ``<stem>-copy<i>``."""
    objects = [{"path": scans[i % len(scans)], "id": f"{Path(scans[i % len(scans)]).stem}-copy{i}"} for i in range(count)]
    path.write_text(json.dumps({"objects": objects}))
    return path


def peak_memory(manifest: Path, out: Path, options: list[str], pythonpath: str) -> dict[str, Any]:
    """Run the dataset command on ``manifest``; the driver's and the workers' peak RSS (MiB)."""
    process = start_run([str(manifest)], out, options, pythonpath)
    peaks: dict[int, int] = {}
    began = time.perf_counter()
    while process.poll() is None:
        for pid in (process.pid, *descendants(process.pid)):
            value = high_water_kib(pid)
            if value is not None:
                peaks[pid] = max(peaks.get(pid, 0), value)
        time.sleep(POLL)
    wall = time.perf_counter() - began
    _, err = process.communicate()
    if process.returncode != 0:
        raise RuntimeError(f"the memory run failed (exit {process.returncode}): {err[-2000:]}")
    driver = peaks.pop(process.pid, 0)
    # The resource tracker is a child too, but holds no rows; the workers are the large ones.
    workers = sorted(peaks.values(), reverse=True)
    return {"driver_mib": driver / 1024, "worker_mib": [value / 1024 for value in workers[:2]], "wall_time": wall}


def memory_runs(scans: Sequence[str], counts: Sequence[int], trials: int, max_steps: int, scratch: Path,
                pythonpath: str) -> dict[str, Any]:
    """:func:`peak_memory` for each object count (free contacts, 2 workers, ``trials`` each)."""
    options = ["--hand", "free", "--trials", str(trials), "--max-steps", str(max_steps), "--workers", "2", "--quiet"]
    runs = []
    for count in counts:
        manifest = write_manifest(scans, count, scratch / f"memory-{count}.json")
        result = {"objects": count, **peak_memory(manifest, scratch / f"memory-{count}", options, pythonpath)}
        print(f"  memory, {count} objects: driver {result['driver_mib']:.0f} MiB, workers "
              f"{', '.join(f'{value:.0f}' for value in result['worker_mib'])} MiB", flush=True)
        runs.append(result)
    return {"scans": [Path(scan).stem for scan in scans], "trials": trials, "max_steps": max_steps, "runs": runs}


def memory_markdown(memory: dict[str, Any]) -> list[str]:
    lines = ["", f"Memory against the number of objects (free contacts, 2 workers, {memory['trials']} trials of at most "
             f"{memory['max_steps']} steps per object; the scans {', '.join(memory['scans'])} repeated under new ids "
             "through a manifest; peak resident set, VmHWM):", "",
             "| objects | driver peak (MiB) | worker peaks (MiB) | wall (s) |", "|---|---|---|---|"]
    for run in memory["runs"]:
        lines.append(f"| {run['objects']} | {run['driver_mib']:.0f} | {', '.join(f'{v:.0f}' for v in run['worker_mib'])} | "
                     f"{run['wall_time']:.0f} |")
    return lines
