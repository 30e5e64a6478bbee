"""The same inputs give the same rows (timings aside) on every engine and worker count."""

from __future__ import annotations

from pathlib import Path

import pytest

from graspqp.dataset import EngineOptions, run_dataset

from .conftest import SETTINGS, comparable_rows


@pytest.mark.parametrize("workers, task", [(1, "object"), (2, "chunk")])
def test_a_local_pool_writes_the_rows_of_the_reference(workers: int, task: str, inputs, reference, tmp_path: Path) -> None:
    report = run_dataset(inputs, tmp_path / "data", SETTINGS, EngineOptions(workers=workers, task=task))
    assert report.status == "complete"
    assert comparable_rows(tmp_path / "data") == comparable_rows(reference)


def test_a_local_ray_cluster_writes_the_rows_of_the_reference(inputs, reference, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'graspqp[ray]'): the Ray engine is not tested")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        report = run_dataset(inputs, tmp_path / "data", SETTINGS, EngineOptions(engine="ray", task="chunk"))
    finally:
        ray.shutdown()
    assert report.status == "complete"
    assert comparable_rows(tmp_path / "data") == comparable_rows(reference)


def test_resuming_a_complete_dataset_on_a_pool_runs_nothing(reference, inputs, tmp_path: Path) -> None:
    import shutil

    shutil.copytree(reference, tmp_path / "data")
    report = run_dataset(inputs, tmp_path / "data", SETTINGS, EngineOptions(workers=2), resume=True)
    assert (report.status, report.ran, report.reused, report.rows) == ("complete", 0, 5, 0)
