"""A run: every object gets its trials, a broken or missing mesh is recorded and skipped,
the manifest summarizes it all, and a directory is never overwritten by accident."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from graspqp.dataset import DatasetError, DatasetSettings, EngineOptions, read_dataset, run_dataset, trial_seed

from .conftest import SETTINGS


def test_broken_and_missing_meshes_are_recorded_and_every_other_object_completes(reference: Path) -> None:
    manifest = json.loads((reference / "_manifest.json").read_text())
    states = {summary["object_id"]: summary for summary in manifest["objects"]}
    assert manifest["status"] == "complete"
    assert {name: s["state"] for name, s in states.items()} == {
        "sphere-0.05": "done", "box-0.04-0.06-0.08": "done", "tiny": "done", "broken": "skipped", "missing": "skipped"}
    assert states["broken"]["reason"].startswith("MeshError: ") and "not a triangle mesh" in states["broken"]["reason"]
    assert "not found" in states["missing"]["reason"] and states["missing"]["mesh_sha256"] is None
    table = read_dataset(reference)
    assert table.num_rows == 3 * SETTINGS.trials
    assert manifest["totals"]["rows"] == table.num_rows
    assert manifest["settings"] == SETTINGS.to_dict() and "pyarrow" in manifest["versions"]


def test_every_trial_has_its_seed_its_start_and_a_scored_final_grasp(reference: Path) -> None:
    rows = [row for row in read_dataset(reference).to_pylist() if row["object_id"] == "sphere-0.05"]
    assert [row["trial"] for row in rows] == list(range(SETTINGS.trials))
    for row in rows:
        assert row["seed"] == trial_seed(SETTINGS.seed, "sphere-0.05", row["trial"])
        import graspqp as gq

        start = gq.load_surface("sphere:0.05", SETTINGS.finger_radius).sample(2, rng=np.random.default_rng(row["seed"]))
        np.testing.assert_allclose(row["initial_points"], start, atol=1e-12)  # put on the surface: ulps
        assert row["status"] in ("converged", "max_steps") and row["steps"] <= SETTINGS.max_steps
        assert np.shape(row["final_contacts"]) == (2, 3) and row["force_closure"] in (True, False)
        assert row["validation_status"] is None and row["epsilon"] >= 0


def test_a_gripper_dataset_records_the_configuration(tmp_path: Path) -> None:
    settings = DatasetSettings(hand="gripper", trials=2, chunk=1, max_steps=20)
    report = run_dataset(["sphere:0.04"], tmp_path / "data", settings, EngineOptions(workers=0))
    rows = read_dataset(tmp_path / "data").to_pylist()
    assert report.status == "complete" and [row["hand"] for row in rows] == ["gripper", "gripper"]
    assert all(len(row["final_configuration"]) == 7 and row["closure_status"] for row in rows)


def test_a_directory_holding_a_dataset_needs_resume_and_the_same_settings(reference: Path, inputs, tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match="--resume"):
        run_dataset(inputs, reference, SETTINGS, EngineOptions(workers=0))
    with pytest.raises(DatasetError, match="other settings.*trials 4 -> 5"):
        run_dataset(inputs, reference, DatasetSettings(trials=5, chunk=2, max_steps=60), EngineOptions(workers=0), resume=True)
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(DatasetError, match="not empty"):
        run_dataset(inputs, tmp_path, SETTINGS, EngineOptions(workers=0))
