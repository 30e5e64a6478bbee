"""Shared inputs of the dataset tests: small analytic objects, a tiny mesh, broken inputs,
and a reference dataset refined in this process that every other engine must reproduce."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("pyarrow", reason="the dataset package needs pyarrow (pip install 'graspqp[dataset]')")

from graspqp.dataset import DatasetSettings, EngineOptions, read_dataset, run_dataset  # noqa: E402
from graspqp.dataset.schema import TIMING_COLUMNS  # noqa: E402

#: Few trials, few steps, two chunks per object: seconds per run.
SETTINGS = DatasetSettings(trials=4, chunk=2, max_steps=60)
SPECS = ["sphere:0.05", "box:0.04,0.06,0.08"]


def write_tiny_mesh(path: Path) -> Path:
    """An icosphere of radius 4 cm (80 triangles) as STL."""
    import trimesh

    trimesh.creation.icosphere(subdivisions=1, radius=0.04).export(path)
    return path


def comparable_rows(root: Path) -> list[dict]:
    """Every row of a dataset without its timings, sorted by (object, trial)."""
    table = read_dataset(root).drop_columns(list(TIMING_COLUMNS))
    return sorted(table.to_pylist(), key=lambda row: (row["object_id"], row["trial"]))


@pytest.fixture(scope="session")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """Two specs, a tiny mesh, a broken mesh file and a missing one."""
    folder = tmp_path_factory.mktemp("inputs")
    tiny = write_tiny_mesh(folder / "tiny.stl")
    broken = folder / "broken.stl"
    broken.write_bytes(b"solid nothing\nthis is not an STL file\n")
    return [*SPECS, str(tiny), str(broken), str(folder / "missing.stl")]


@pytest.fixture(scope="session")
def reference(inputs: list[str], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The inputs refined in this process (workers=0): what every engine must write."""
    root = tmp_path_factory.mktemp("reference") / "data"
    run_dataset(inputs, root, SETTINGS, EngineOptions(workers=0))
    return root
