"""Killing a run on purpose: how the fault benchmark and the tests interrupt a dataset run.

A run is started as a real ``mesh-grasp dataset`` process in its own process group
(:func:`start_run`); :func:`wait_for_partition` waits until it has written an object;
:func:`kill_run` kills the driver and its workers (a killed job), :func:`pool_workers`
finds the pool processes to kill one (a killed worker), :func:`ray_task_workers` the Ray
workers running a task, :func:`descendants` a process tree. Linux only (``/proc``).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Sequence

from .store import DatasetStore

#: Seconds to wait for a run's first partition before calling the run hung.
PARTITION_TIMEOUT = 600.0


def start_run(inputs: Sequence[str], out: str | Path, options: Sequence[str], pythonpath: str | None = None) -> subprocess.Popen:
    """``python -m graspqp.app.cli dataset INPUTS --out OUT OPTIONS`` in a new process group."""
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = pythonpath
    command = [sys.executable, "-m", "graspqp.app.cli", "dataset", *inputs, "--out", str(out), *options]
    return subprocess.Popen(command, env=env, start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def complete_partitions(out: str | Path) -> int:
    return sum(1 for _ in DatasetStore(out).partitions())


def wait_for_partition(out: str | Path, process: subprocess.Popen, timeout: float = PARTITION_TIMEOUT) -> int:
    """Wait until ``out`` holds a complete partition; return how many it holds.

    Raises:
        RuntimeError: the run ended first (with its stderr), or ``timeout`` passed.
    """
    deadline = time.monotonic() + timeout
    while True:
        count = complete_partitions(out)
        if count:
            return count
        if process.poll() is not None:
            raise RuntimeError(f"the run ended (exit {process.returncode}) before writing a partition: {process.communicate()[1]}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"no partition in {out} after {timeout:g} s")
        time.sleep(0.02)


def _processes() -> list[tuple[int, int, str]]:
    """(pid, parent pid, command line) of every process this user can see."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parent_pid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            cmdline = (stat.parent / "cmdline").read_bytes().decode(errors="replace")
        except (OSError, IndexError, ValueError):
            continue
        found.append((int(stat.parent.name), parent_pid, cmdline))
    return found


def descendants(root: int) -> set[int]:
    """Pids of the children of ``root``, their children, and so on."""
    children: dict[int, list[int]] = {}
    for pid, parent_pid, _ in _processes():
        children.setdefault(parent_pid, []).append(pid)
    found: set[int] = set()
    stack = [root]
    while stack:
        for child in children.get(stack.pop(), []):
            if child not in found:
                found.add(child)
                stack.append(child)
    return found


def pool_workers(parent: int) -> list[int]:
    """Pids of the pool processes of the driver ``parent`` (not its resource tracker)."""
    return sorted(pid for pid, parent_pid, cmdline in _processes()
                  if parent_pid == parent and "spawn_main" in cmdline and "resource_tracker" not in cmdline)


def ray_task_workers() -> list[int]:
    """Pids of Ray workers running a dataset task now (Ray titles them ``ray::run_unit``)."""
    return sorted(pid for pid, _, cmdline in _processes() if cmdline.startswith("ray::run_unit"))


def kill_run(process: subprocess.Popen) -> None:
    """SIGKILL the run's whole process group (driver and workers) and reap the driver."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    process.communicate()


def kill_a_ray_task_later(out: str | Path, timeout: float = PARTITION_TIMEOUT) -> list[int]:
    """Once ``out`` holds a partition, SIGKILL one Ray worker running a task (from a thread).

    Returns the list the killed pid is appended to (empty if no task was running by then).
    """
    killed: list[int] = []

    def kill() -> None:
        deadline = time.monotonic() + timeout
        while not complete_partitions(out) and time.monotonic() < deadline:
            time.sleep(0.02)
        while time.monotonic() < deadline and not killed:
            for pid in ray_task_workers()[:1]:
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.01)

    threading.Thread(target=kill, daemon=True).start()
    return killed
