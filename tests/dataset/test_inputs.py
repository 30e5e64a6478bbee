"""INPUTS: folders, CSV and JSON manifests, specs and bundled names become objects with unique ids."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graspqp.dataset import DatasetError, ObjectSpec, resolve_inputs
from graspqp.dataset.inputs import content_hash

from .conftest import write_tiny_mesh


def test_a_folder_gives_every_mesh_below_it_with_its_path_as_id(tmp_path: Path) -> None:
    (tmp_path / "cans").mkdir()
    write_tiny_mesh(tmp_path / "cans" / "soup can.stl")
    write_tiny_mesh(tmp_path / "ball.stl")
    (tmp_path / "notes.txt").write_text("not a mesh")
    objects = resolve_inputs([str(tmp_path)])
    assert [o.id for o in objects] == ["ball", "cans__soup_can"]
    assert all(Path(o.source).is_absolute() and o.kind == "mesh" for o in objects)


def test_csv_and_json_manifests_give_ids_scales_and_masses(tmp_path: Path) -> None:
    write_tiny_mesh(tmp_path / "ball.stl")
    (tmp_path / "objects.csv").write_text("path,id,scale,mass\nball.stl,small-ball,0.5,0.1\nsphere:0.05,,,\n")
    (tmp_path / "objects.json").write_text(json.dumps({"objects": [{"path": str(tmp_path / "ball.stl"), "mass": 0.2}]}))
    csv_objects = resolve_inputs([str(tmp_path / "objects.csv")])
    assert csv_objects == [
        ObjectSpec("small-ball", str(tmp_path / "ball.stl"), "mesh", 0.5, 0.1),
        ObjectSpec("sphere-0.05", "sphere:0.05", "spec", 1.0, None),
    ]
    assert resolve_inputs([str(tmp_path / "objects.json")]) == [ObjectSpec("ball", str(tmp_path / "ball.stl"), mass=0.2)]


@pytest.mark.parametrize("manifest, message", [
    ("path,colour\nball.stl,red\n", "unknown field"),
    ("path,scale\nball.stl,-1\n", "scale must be"),
    ("path,scale\nsphere:0.05,2\n", "scaled numbers"),
    ("path,id\nball.stl,a/b\n", "may only hold"),
    ("path\nball.stl\nball.stl\n", "two objects have the id 'ball'"),
])
def test_a_bad_manifest_is_refused_before_anything_runs(tmp_path: Path, manifest: str, message: str) -> None:
    (tmp_path / "objects.csv").write_text(manifest)
    with pytest.raises(DatasetError, match=message):
        resolve_inputs([str(tmp_path / "objects.csv")])


def test_no_inputs_an_empty_folder_and_a_missing_manifest_are_errors(tmp_path: Path) -> None:
    for inputs, message in (([], "no inputs"), ([str(tmp_path)], "holds no mesh"), ([str(tmp_path / "x.csv")], "not found")):
        with pytest.raises(DatasetError, match=message):
            resolve_inputs(inputs)


def test_the_content_hash_is_of_the_bytes(tmp_path: Path) -> None:
    mesh = write_tiny_mesh(tmp_path / "ball.stl")
    first = content_hash(ObjectSpec("ball", str(mesh)))
    mesh.write_bytes(mesh.read_bytes() + b"\n")
    assert first is not None and content_hash(ObjectSpec("ball", str(mesh))) != first
    assert content_hash(ObjectSpec("gone", str(tmp_path / "gone.stl"))) is None
