"""Fuzzing the object inputs: every analytic spec kind x bad number lists, corrupt and
degenerate meshes in every accepted format, unreadable paths, and batch sizes of starts and
hand configurations. Each is the package's own error with the reason (exit 3 on the command
line, one line), never a "repaired" different object, a numpy warning or a bare exception."""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path

import numpy as np
import pytest

import graspqp as gq
from graspqp._validate import MAX_BATCH, MAX_CONTACTS
from graspqp.app.cli import main
from graspqp.app.exits import EXIT_INPUT
from graspqp.errors import InvalidInputError, MeshError
from graspqp.geometry.meshes import MESH_FORMATS
from graspqp.geometry.solids import SPEC_KINDS
from graspqp.refinement.starts import clear_gripper_starts, free_contact_starts, gripper_starts


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


BAD_NUMBERS = ["nan", "inf", "-inf", "-0.05", "0", "1e308", "1e-300", "abc", "", "1" * 85, "0x10", "1_0", "1e3000"]


def _bad_lists(count: int) -> list[str]:
    """Wrong counts, each bad number in each place, and stray commas, for a kind of ``count`` numbers."""
    lists = [",".join(["0.05"] * k) for k in range(count + 3) if k != count]
    for bad in BAD_NUMBERS:
        for place in range(count):
            numbers = ["0.05"] * count
            numbers[place] = bad
            lists.append(",".join(numbers))
    good = ",".join(["0.05"] * count)
    return lists + [good + ",", "," + good, good.replace(",", ",,", 1) if count > 1 else "0.05,,", ",,,"]


SPEC_CASES = [f"{kind}:{numbers}" for kind, (example, _) in SPEC_KINDS.items()
              for numbers in _bad_lists(example.count(",") + 1)]


@pytest.mark.parametrize("kind", sorted(SPEC_KINDS))
def test_every_spec_kind_refuses_every_bad_number_list(kind: str) -> None:
    cases = [case for case in SPEC_CASES if case.startswith(kind + ":")]
    assert len(cases) >= 20
    for spec in cases:
        with pytest.raises(InvalidInputError) as caught:
            gq.parse_spec(spec, 0.01)
        assert caught.value.argument in ("spec", "radius", "semi_axes", "extents", "height"), (spec, caught.value)
        assert "\n" not in str(caught.value)


@pytest.mark.parametrize("kind", sorted(SPEC_KINDS))
def test_every_spec_kind_accepts_its_example(kind: str) -> None:
    example = SPEC_KINDS[kind][0].replace("R", "0.05").replace("H", "0.1")
    numbers = ",".join("0.05" for _ in example.split(","))
    radius = 0.0 if kind in ("sphere", "ellipsoid") else 0.01  # box and cylinder need a fingertip
    assert isinstance(gq.parse_spec(f"{kind}:{numbers}", radius), gq.Surface)


# ---------------------------------------------------------------------------------- meshes


def _box_bytes(suffix: str, mesh=None) -> bytes:
    import trimesh

    mesh = trimesh.creation.box((0.05, 0.05, 0.05)) if mesh is None else mesh
    if suffix == ".gltf":  # a self-contained glTF: the buffers embedded as data URIs
        files = mesh.export(file_type="gltf", embed_buffers=True)
        return files["model.gltf"]
    data = mesh.export(file_type=suffix[1:])
    return data.encode() if isinstance(data, str) else data


def _degenerate(kind: str):
    import trimesh

    if kind == "single triangle":
        return trimesh.Trimesh([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0]], [[0, 1, 2]], process=False)
    if kind == "collinear":
        return trimesh.Trimesh([[0, 0, 0], [0.05, 0, 0], [0.1, 0, 0], [0.02, 0, 0]], [[0, 1, 2], [0, 1, 3]], process=False)
    huge = trimesh.creation.box((0.05, 0.05, 0.05))
    huge.vertices *= 1e200  # finite in float32 formats too? no: they overflow to inf, refused as such
    return huge


def _corrupt_files(directory: Path) -> dict[str, Path]:
    """name -> file, for every accepted format: truncated, garbage, empty, single triangle, collinear, huge."""
    rng = np.random.default_rng(0)
    files: dict[str, Path] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # exporting 1e200 coordinates to float32 formats overflows, on purpose
        for suffix in MESH_FORMATS:
            good = _box_bytes(suffix)
            contents = {"truncated": good[: len(good) // 2], "garbage": rng.integers(0, 256, 2000, dtype=np.uint8).tobytes(),
                        "empty": b""}
            for kind in ("single triangle", "collinear", "huge coordinates"):
                contents[kind] = _box_bytes(suffix, _degenerate(kind))
            for kind, data in contents.items():
                path = directory / f"{kind.replace(' ', '_')}{suffix}"
                path.write_bytes(data)
                files[f"{suffix[1:]} {kind}"] = path
    ascii_stl = directory / "ascii_truncated.stl"
    import trimesh

    ascii_stl.write_text(trimesh.exchange.stl.export_stl_ascii(trimesh.creation.box((0.05,) * 3))[:700])
    files["ascii stl truncated"] = ascii_stl
    obj = {"obj nan text": "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n",
           "obj non-numeric": "v 0 0 0\nv abc 0 0\nv 0 1 0\nf 1 2 3\n",
           "obj bad index": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
           "obj zero faces": "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"}
    for name, text in obj.items():
        path = directory / f"{name.replace(' ', '_')}.obj"
        path.write_text(text)
        files[name] = path
    folder = directory / "folder.stl"
    folder.mkdir()
    files["directory named .stl"] = folder
    return files


@pytest.fixture(scope="module")
def corrupt_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return _corrupt_files(tmp_path_factory.mktemp("corrupt"))


def test_formats_cover_the_accepted_ones(corrupt_files: dict[str, Path]) -> None:
    assert {".stl", ".obj", ".ply", ".off", ".glb", ".gltf"} <= set(MESH_FORMATS)
    assert len(corrupt_files) == 6 * len(MESH_FORMATS) + 6


def test_every_corrupt_or_degenerate_mesh_is_refused_with_its_reason(corrupt_files: dict[str, Path]) -> None:
    for name, path in corrupt_files.items():
        with pytest.raises(MeshError) as caught:
            gq.load_surface(str(path), fingertip_radius=0.01)
        message = str(caught.value)
        assert str(path) in message and "\n" not in message, (name, message)
        if "single triangle" in name or "collinear" in name:
            assert "flat" in message, (name, message)  # never closed into a zero-volume "solid"
        if "huge" in name or "nan" in name:
            assert "NaN or infinite" in message or "outside the valid" in message, (name, message)


def test_a_corrupt_mesh_on_the_command_line_is_one_line_and_exit_3(corrupt_files: dict[str, Path]) -> None:
    for name in ("stl truncated", "glb garbage", "obj single triangle", "off empty", "obj nan text"):
        out, err = io.StringIO(), io.StringIO()
        code = main(["refine", str(corrupt_files[name]), "--trials", "1", "--quiet"], out=out, err=err)
        lines = err.getvalue().strip().splitlines()
        assert code == EXIT_INPUT and len(lines) == 1 and lines[0].startswith("mesh-grasp: error:"), (name, err.getvalue())


def test_an_unreadable_mesh_says_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # We run as root, who reads any file: the permission error is what open() would raise.
    from graspqp.geometry import meshes

    path = tmp_path / "box.stl"
    path.write_bytes(_box_bytes(".stl"))

    def refuse(file, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(file))

    monkeypatch.setattr(meshes, "open", refuse, raising=False)
    with pytest.raises(MeshError, match="cannot read .*Permission denied"):
        gq.load_mesh(path)


def test_a_mesh_in_an_unsearchable_folder_says_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    path = locked / "box.stl"
    path.write_bytes(_box_bytes(".stl"))
    real_stat = os.stat

    def stat(target, *args, **kwargs):
        if str(target).startswith(str(locked) + os.sep):
            raise PermissionError(13, "Permission denied", str(target))
        return real_stat(target, *args, **kwargs)

    monkeypatch.setattr(os, "stat", stat)
    with pytest.raises(MeshError, match="permission denied .*not searchable"):
        gq.load_mesh(path)


# ------------------------------------------------------------------------- batch limits


@pytest.mark.parametrize("count", [MAX_BATCH + 1, 10**85, -1, 1.5, "3", None])
def test_start_counts_are_checked_before_anything_is_drawn(count) -> None:
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    gripper = gq.TwoFingerGripper()
    for make in (lambda: free_contact_starts(sphere, count), lambda: gripper_starts(sphere, gripper, count),
                 lambda: clear_gripper_starts(sphere, gripper, count)):
        with pytest.raises(InvalidInputError) as caught:
            make()
        assert caught.value.argument == "count"
        if isinstance(count, int) and count > 0:
            assert str(MAX_BATCH) in str(caught.value)  # the limit is named


def test_contact_and_configuration_batches_name_their_limit() -> None:
    sphere = gq.Sphere(0.05)
    gripper = gq.TwoFingerGripper()
    cases = [
        (lambda: free_contact_starts(sphere, 1, contacts=MAX_CONTACTS + 1), "contacts", MAX_CONTACTS),
        (lambda: gq.refine_batch(sphere, np.broadcast_to(0.05, (MAX_BATCH + 1, 2, 3)), max_steps=1), "initial", MAX_BATCH),
        (lambda: gq.refine_batch(sphere, np.broadcast_to(0.05, (1, MAX_CONTACTS + 1, 3)), max_steps=1), "initial",
         MAX_CONTACTS),
        (lambda: gq.refine_batch(sphere, np.broadcast_to(0.0, (MAX_BATCH + 1, gripper.dof)), hand=gripper, max_steps=1),
         "initial_configuration", MAX_BATCH),
        (lambda: gripper.check_configuration(np.zeros((MAX_BATCH + 1, gripper.dof)), "q"), "q", MAX_BATCH),
    ]
    for call, argument, limit in cases:
        with pytest.raises(InvalidInputError) as caught:
            call()
        assert caught.value.argument == argument and str(limit) in str(caught.value), str(caught.value)


@pytest.mark.parametrize("bad", [np.zeros(7, complex), "abc", None, np.zeros(3), np.full(7, np.nan), [[object()] * 7]])
def test_hand_configurations_of_the_wrong_kind_are_refused(bad) -> None:
    with pytest.raises(InvalidInputError) as caught:
        gq.TwoFingerGripper().check_configuration(bad, "q")
    assert caught.value.argument == "q"
