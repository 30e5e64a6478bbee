"""A worker keeps the last object it loaded for the next unit of the same object, and never
serves it to a unit whose mesh bytes or offset radius differ."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import trimesh

from graspqp.dataset import EngineOptions, run_dataset
from graspqp.dataset.inputs import ObjectSpec, content_hash
from graspqp.dataset.worker import WorkUnit, run_unit

from .conftest import SETTINGS, SPECS


def unit_of(spec: ObjectSpec, first: int, settings=SETTINGS) -> WorkUnit:
    return WorkUnit(spec, content_hash(spec), settings, (tuple(range(first, first + settings.chunk)),))


def test_the_next_unit_of_the_same_object_reuses_it_and_counts_no_load() -> None:
    spec = ObjectSpec("ball", "sphere:0.045", kind="spec")
    first, second = run_unit(unit_of(spec, 0)), run_unit(unit_of(spec, 2))
    assert (first.loaded, second.loaded) == (True, False)
    assert first.load_time > 0.0 and second.load_time == 0.0
    # The rows still carry the object's load time (time_load_s), whichever unit loaded it.
    assert second.table.column("time_load_s").to_pylist() == first.table.column("time_load_s").to_pylist()


def test_a_changed_mesh_or_offset_radius_is_loaded_again_never_served_stale(tmp_path: Path) -> None:
    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(subdivisions=2, radius=0.04).export(path)
    spec = ObjectSpec("ball", str(path))
    small = run_unit(unit_of(spec, 0))
    trimesh.creation.icosphere(subdivisions=2, radius=0.06).export(path)  # same path and spec, new bytes
    large = run_unit(unit_of(spec, 0))
    assert large.loaded and large.unit.content_hash != small.unit.content_hash
    radius = lambda result: np.linalg.norm(np.array(result.table.column("final_contacts").to_pylist()), axis=-1)  # noqa: E731
    assert np.allclose(radius(small), 0.04, atol=2e-3) and np.allclose(radius(large), 0.06, atol=2e-3)
    thicker = replace(SETTINGS, finger_radius=2 * SETTINGS.finger_radius)
    offset = run_unit(unit_of(spec, 0, thicker))
    assert offset.loaded  # the same mesh with another offset radius is another object
    again = run_unit(unit_of(spec, 2, thicker))
    assert not again.loaded


def test_the_manifest_counts_each_objects_loads(tmp_path: Path) -> None:
    # One fresh worker runs the units in input order: each object is loaded once, by its first unit.
    run_dataset(SPECS, tmp_path / "data", SETTINGS, EngineOptions(workers=1))
    manifest = json.loads((tmp_path / "data" / "_manifest.json").read_text())
    assert {summary["object_id"]: summary["loads"] for summary in manifest["objects"]} == {
        "sphere-0.05": 1, "box-0.04-0.06-0.08": 1}
