"""The same inputs give the same rows (timings aside) on every engine and worker count."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from graspqp.dataset import EngineOptions, run_dataset

from .conftest import SETTINGS, comparable_rows


@pytest.mark.parametrize("workers, task", [(1, "object"), (2, "chunk")])
def test_a_local_pool_writes_the_rows_of_the_reference(workers: int, task: str, inputs, reference, tmp_path: Path) -> None:
    report = run_dataset(inputs, tmp_path / "data", SETTINGS, EngineOptions(workers=workers, task=task))
    assert report.status == "complete"
    assert comparable_rows(tmp_path / "data") == comparable_rows(reference)


def niceness() -> int:
    return os.nice(0)


def test_a_local_ray_cluster_writes_the_rows_of_the_reference_and_listens_on_loopback_only(
        inputs, reference, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'graspqp[ray]'): the Ray engine is not tested")
    from graspqp.dataset.engines.ray_engine import WORKER_NICENESS_VARIABLE, start_local_cluster
    from graspqp.dataset.listeners import is_loopback, tree_listeners

    saved = os.environ.pop(WORKER_NICENESS_VARIABLE, None)
    try:
        start_local_cluster(2)
        try:
            report = run_dataset(inputs, tmp_path / "data", SETTINGS, EngineOptions(engine="ray", task="chunk"))
            listeners = tree_listeners()  # the driver, GCS, raylet, workers: all still up
            worker_niceness = ray.get(ray.remote(niceness).remote())
        finally:
            ray.shutdown()
        assert WORKER_NICENESS_VARIABLE not in os.environ  # set for the cluster's start only
    finally:
        if saved is not None:
            os.environ[WORKER_NICENESS_VARIABLE] = saved
    assert worker_niceness == os.nice(0), "the workers keep the driver's niceness, as the pool's do (Ray's default: +15)"
    assert report.status == "complete"
    assert comparable_rows(tmp_path / "data") == comparable_rows(reference)
    assert listeners and [entry for entry in listeners if not is_loopback(entry[1])] == []


@pytest.mark.parametrize("address, loopback", [
    ("0100007F:1F90", "127.0.0.1:8080"), ("0000000000000000FFFF00000100007F:0050", "[::ffff:127.0.0.1]:80"),
    ("00000000000000000000000001000000:0016", "[::1]:22"), ("020200C0:0016", "192.0.2.2:22"),
    ("00000000:0016", "0.0.0.0:22")])
def test_proc_net_addresses_are_read_and_judged(address: str, loopback: str) -> None:
    from graspqp.dataset.listeners import is_loopback, proc_address

    assert proc_address(address) == loopback
    assert is_loopback(loopback) == loopback.startswith(("127.", "[::ffff:127.", "[::1]"))


def test_resuming_a_complete_dataset_on_a_pool_runs_nothing(reference, inputs, tmp_path: Path) -> None:
    import shutil

    shutil.copytree(reference, tmp_path / "data")
    report = run_dataset(inputs, tmp_path / "data", SETTINGS, EngineOptions(workers=2), resume=True)
    assert (report.status, report.ran, report.reused, report.rows) == ("complete", 0, 5, 0)
