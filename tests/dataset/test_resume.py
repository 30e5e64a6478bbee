"""Interrupted runs: a killed driver plus ``--resume``, and a killed worker, lose and
duplicate no row. The runs are real ``mesh-grasp dataset`` processes killed with SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path

import pytest

from graspqp.dataset import DatasetSettings, EngineOptions, read_dataset, resolve_inputs, run_dataset
from graspqp.dataset.faults import complete_partitions, kill_run, pool_workers, start_run, wait_for_partition
from graspqp.dataset.store import PARTITION_FILE, DatasetStore

from .conftest import comparable_rows

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="finds worker processes through /proc (Linux)")

REPO = Path(__file__).resolve().parents[2]
OBJECTS = [f"box:0.04,0.0{5 + index % 4},0.0{6 + index // 4}" for index in range(8)]
SETTINGS = DatasetSettings(trials=4, chunk=2, max_steps=150)
OPTIONS = ["--trials", "4", "--chunk", "2", "--max-steps", "150", "--quiet"]


def start(root: Path, *extra: str) -> subprocess.Popen:
    return start_run(OBJECTS, root, [*OPTIONS, *extra], pythonpath=str(REPO))


def assert_every_row_once(root: Path) -> None:
    keys = [(row["object_id"], row["trial"]) for row in read_dataset(root).select(["object_id", "trial"]).to_pylist()]
    assert len(keys) == len(set(keys)) == len(OBJECTS) * SETTINGS.trials


def test_a_killed_driver_resumes_without_losing_or_duplicating_rows(tmp_path: Path) -> None:
    root = tmp_path / "data"
    process = start(root, "--workers", "1")
    wait_for_partition(root, process)
    kill_run(process)  # the driver and its workers, as a killed job
    written = [object_id for object_id, _ in DatasetStore(root).partitions()]
    assert 0 < len(written) < len(OBJECTS), "the kill must land mid-run"
    unfinished = [spec.id for spec in resolve_inputs(OBJECTS) if spec.id not in written]
    stale = root / f"object={unfinished[0]}" / f".{PARTITION_FILE}.abc.tmp"  # as if killed while writing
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
        wait_for_partition(root, process)
        victims = pool_workers(process.pid)
        assert victims, "the pool has workers"
        os.kill(victims[0], signal.SIGKILL)
        assert complete_partitions(root) < len(OBJECTS), "the kill must land mid-run"
        out, err = process.communicate(timeout=300)
    finally:
        if process.poll() is None:
            kill_run(process)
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
