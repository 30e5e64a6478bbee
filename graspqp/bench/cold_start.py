"""Cold start: ``mesh-grasp --help``, and the time to the first step on a 16k-face scan (``benchmarks/perf_core.py``).

Each figure is measured in fresh subprocesses (median of ``repeats``), wall and CPU time (the
CPU time is what other jobs on the cores do not inflate):

* ``mesh-grasp --help``: the installed console script beside this interpreter, run by it
  (what a fresh virtual environment's ``mesh-grasp`` is; a pyenv shim in front of it adds its
  own start, ~0.25 s, that is not the package's), or ``python -m graspqp`` when none is
  installed (the same entry point, :mod:`graspqp.app.entry`); wall and CPU time;
* the bundled mustard bottle (16,380 faces): importing graspqp, trimesh and FCL; then
  :func:`graspqp.load_surface` (mesh load, repair check, offset tables, BVH) and the first
  refinement step (``refine(..., max_steps=1, closure=None)``: one query, residuals, law,
  trial query) — "time to first step" is these two — with the disk cache of tables
  (:mod:`graspqp.surfaces.table_cache`) off, empty (built and written), and warm (read).
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from typing import Any

import numpy as np

from .arguments import as_repeats

__all__ = ["COLD_START_TARGETS", "cold_start"]

#: Issue 11's targets, seconds.
COLD_START_TARGETS = {"help": 0.5, "first_step": 0.3}

_FIRST_STEP = """
import time
marks = [(time.perf_counter(), time.process_time())]
import graspqp, trimesh, fcl
from graspqp import load_surface, refine
marks.append((time.perf_counter(), time.process_time()))
surface = load_surface("mustard_bottle", 0.01)
marks.append((time.perf_counter(), time.process_time()))
refine(surface, surface.sample(2, rng=0), max_steps=1, closure=None)
marks.append((time.perf_counter(), time.process_time()))
print(*[b[i] - a[i] for i in (0, 1) for a, b in zip(marks, marks[1:])])
"""


def help_command() -> list[str]:
    """The ``mesh-grasp --help`` a user runs: the console script beside ``sys.executable``, else ``-m graspqp``."""
    script = shutil.which("mesh-grasp", path=os.path.dirname(sys.executable))
    return [sys.executable, script, "--help"] if script else [sys.executable, "-m", "graspqp", "--help"]


def _help_seconds(repeats: int) -> tuple[list[float], list[float]]:
    """Wall and CPU (user + sys of the child) seconds of each ``--help`` run."""
    walls, cpus = [], []
    command = help_command()
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        begin = time.perf_counter()
        subprocess.run(command, capture_output=True, check=True)
        walls.append(time.perf_counter() - begin)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return walls, cpus


def _first_step(environment: dict[str, str]) -> list[float]:
    output = subprocess.run([sys.executable, "-c", _FIRST_STEP], capture_output=True, text=True, check=True,
                            env=environment).stdout
    return [float(value) for value in output.split()]


def _medians(samples: list[list[float]]) -> dict[str, float]:
    """Medians of (imports, load, first step) wall and CPU seconds; time to first step = load + first step."""
    imports, load, step, imports_cpu, load_cpu, step_cpu = (float(np.median(column)) for column in zip(*samples))
    return {"import_seconds": imports, "load_seconds": load, "first_step_seconds": step,
            "time_to_first_step_seconds": load + step, "import_cpu_seconds": imports_cpu,
            "load_cpu_seconds": load_cpu, "first_step_cpu_seconds": step_cpu,
            "time_to_first_step_cpu_seconds": load_cpu + step_cpu}


def cold_start(repeats: int = 5) -> dict[str, Any]:
    """The figures of the module docstring (``repeats`` fresh processes each; InvalidInputError outside [1, MAX_REPEATS])."""
    repeats = as_repeats(repeats)
    help_samples, help_cpu = _help_seconds(repeats)
    environment = {**os.environ}
    environment.pop("GRASPQP_NO_TABLE_CACHE", None)
    with tempfile.TemporaryDirectory() as cache:
        with_cache = {**environment, "GRASPQP_CACHE_DIR": cache}
        empty = []
        for _ in range(repeats):
            for entry in os.scandir(cache):  # empty again: each sample builds and writes
                if entry.is_dir():
                    for inner in os.scandir(entry.path):
                        os.unlink(inner.path)
            empty.append(_first_step(with_cache))
        warm = [_first_step(with_cache) for _ in range(repeats)]
    off = [_first_step({**environment, "GRASPQP_NO_TABLE_CACHE": "1"}) for _ in range(repeats)]
    return {
        "help_seconds_median": float(np.median(help_samples)),
        "help_seconds_all": help_samples,
        "help_cpu_seconds_median": float(np.median(help_cpu)),
        "help_command": " ".join(os.path.basename(part) for part in help_command()),
        "mustard_bottle": {"cache_off": _medians(off), "cache_empty": _medians(empty), "cache_warm": _medians(warm)},
        "repeats": repeats,
    }
