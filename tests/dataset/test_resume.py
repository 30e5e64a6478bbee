"""Interrupted runs: a killed driver plus ``--resume``, and a killed worker, lose and
duplicate no row. The runs are real ``mesh-grasp dataset`` processes killed with SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspqp.dataset import DatasetSettings, EngineOptions, read_dataset, run_dataset
from graspqp.dataset.store import PARTITION_FILE, DatasetStore

from .conftest import comparable_rows

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds worker processes through /proc (Linux)")

REPO = Path(__file__).resolve().parents[2]
OBJECTS = [f"box:0.04,0.0{5 + index % 4},0.0{6 + index // 4}" for index in range(8)]
SETTINGS = DatasetSettings(trials=4, chunk=2, max_steps=150)
OPTIONS = ["--trials", "4", "--chunk", "2", "--max-steps", "150", "--quiet"]


def start(root: Path, *extra: str) -> subprocess.Popen:
    """``mesh-grasp dataset OBJECTS --out root`` in its own process group."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    command = [sys.executable, "-m", "graspqp.cli", "dataset", *OBJECTS, "--out", str(root), *OPTIONS, *extra]
    return subprocess.Popen(command, env=env, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_first_partition(root: Path, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + 300  # a generous guard against a hung run, not a timed assertion
    while not any(DatasetStore(root).partitions()):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no partition was written"
        time.sleep(0.02)


def workers_of(parent: int) -> list[int]:
    """Pool processes started by ``parent`` (not its multiprocessing resource tracker)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmdline = (stat.parent / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if int(fields[1]) == parent and "spawn_main" in cmdline and "resource_tracker" not in cmdline:
            found.append(int(stat.parent.name))
    return found


def assert_every_row_once(root: Path) -> None:
    keys = [(row["object_id"], row["trial"]) for row in read_dataset(root).select(["object_id", "trial"]).to_pylist()]
    assert len(keys) == len(set(keys)) == len(OBJECTS) * SETTINGS.trials


def test_a_killed_driver_resumes_without_losing_or_duplicating_rows(tmp_path: Path) -> None:
    root = tmp_path / "data"
    process = start(root, "--workers", "1")
    wait_for_first_partition(root, process)
    os.killpg(process.pid, signal.SIGKILL)  # the driver and its workers, as a killed job
    process.communicate()
    written = [object_id for object_id, _ in DatasetStore(root).partitions()]
    assert 0 < len(written) < len(OBJECTS), "the kill must land mid-run"
    unfinished = [path for path in sorted(root.glob("object=*")) if path.name.split("=", 1)[1] not in written]
    stale = (unfinished[0] if unfinished else root / "object=x").joinpath(f".{PARTITION_FILE}.abc.tmp")
    stale.parent.mkdir(exist_ok=True)
    stale.write_bytes(b"half a file")
    report = run_dataset(OBJECTS, root, SETTINGS, EngineOptions(workers=0), resume=True)
    assert report.status == "complete" and report.reused == len(written)
    assert not stale.exists()
    assert_every_row_once(root)
    fresh = tmp_path / "fresh"
    run_dataset(OBJECTS, fresh, SETTINGS, EngineOptions(workers=0))
    assert comparable_rows(root) == comparable_rows(fresh)


def test_a_killed_worker_is_replaced_and_no_row_is_lost_or_duplicated(tmp_path: Path) -> None:
    root = tmp_path / "data"
    process = start(root, "--workers", "2", "--task", "chunk")
    try:
        wait_for_first_partition(root, process)
        victims = workers_of(process.pid)
        assert victims, "the pool has workers"
        os.kill(victims[0], signal.SIGKILL)
        assert len(list(DatasetStore(root).partitions())) < len(OBJECTS), "the kill must land mid-run"
        out, err = process.communicate(timeout=300)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 0, err
    assert_every_row_once(root)


def test_a_truncated_partition_is_not_complete_and_is_written_again(tmp_path: Path) -> None:
    root = tmp_path / "data"
    settings = DatasetSettings(trials=2, chunk=2, max_steps=20)
    run_dataset(["sphere:0.05"], root, settings, EngineOptions(workers=0))
    path = DatasetStore(root).partition_path("sphere-0.05")
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])  # what a non-atomic writer could leave
    assert DatasetStore(root).partition_summary("sphere-0.05") is None
    report = run_dataset(["sphere:0.05"], root, settings, EngineOptions(workers=0), resume=True)
    assert report.reused == 0 and read_dataset(root).num_rows == 2
