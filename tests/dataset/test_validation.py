"""``mesh-grasp dataset --validate``: the validation_* columns filled by the physics hook, the
same rows on every engine, and null columns without it."""

from __future__ import annotations

from pathlib import Path

import pytest

from graspqp.app import cli
from graspqp.dataset import DatasetSettings, EngineOptions, read_dataset, run_dataset
from graspqp.dataset.settings import VALIDATION_PRESETS

from .conftest import comparable_rows

pytest.importorskip("mujoco", reason="the physics extra is not installed (pip install graspqp[physics])")

VALIDATION_COLUMNS = ("validation_status", "validation_success", "validation_drift_m", "validation_rotation_deg")
#: Two trials in chunks of one on an analytic sphere (a manifest-free spec: the preset's mass).
ARGS = ["sphere:0.05", "--trials", "2", "--chunk", "1", "--max-steps", "200"]


@pytest.fixture(scope="module")
def validated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``mesh-grasp dataset --validate`` in this process."""
    root = tmp_path_factory.mktemp("validated") / "data"
    assert cli.main(["dataset", *ARGS, "--out", str(root), "--validate", "--workers", "0", "-q"]) == 0
    return root


def test_dataset_validate_fills_the_validation_columns(validated: Path) -> None:
    rows = read_dataset(validated).to_pylist()
    assert len(rows) == 2
    for row in rows:
        assert row["status"] == "converged"
        assert (row["validation_status"], row["validation_success"]) == ("held", True)
        assert 0.0 <= row["validation_drift_m"] < 0.005 and 0.0 <= row["validation_rotation_deg"] < 10.0


def test_validated_rows_are_the_same_on_a_pool(validated: Path, tmp_path: Path) -> None:
    settings = DatasetSettings(trials=2, chunk=1, max_steps=200, validate=True)
    report = run_dataset(["sphere:0.05"], tmp_path / "data", settings, EngineOptions(workers=2, task="chunk"))
    assert report.status == "complete"
    assert comparable_rows(tmp_path / "data") == comparable_rows(validated)


def test_without_validate_the_columns_stay_null(tmp_path: Path) -> None:
    run_dataset(["sphere:0.05"], tmp_path / "data", DatasetSettings(trials=1, max_steps=50), EngineOptions(workers=0))
    (row,) = read_dataset(tmp_path / "data").to_pylist()
    assert all(row[column] is None for column in VALIDATION_COLUMNS)


def test_the_settings_name_the_physics_presets() -> None:
    from graspqp.errors import UnknownNameError
    from graspqp.physics import PRESETS

    assert VALIDATION_PRESETS == tuple(PRESETS) == cli.PRESET_NAMES
    assert DatasetSettings(validate=True, preset="dexgraspbench").to_dict()["preset"] == "dexgraspbench"
    with pytest.raises(UnknownNameError):
        DatasetSettings(preset="nope")
