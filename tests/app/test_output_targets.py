"""Output targets that must not be destroyed: special files, symlinks, inputs, over-long names, failed writes."""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path
from typing import Any

import pytest

from graspqp.app.exits import EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, EXIT_USAGE
from graspqp.atomic import AtomicOutputs, atomic_write

from .helpers import run_in_process

QUICK = ["--trials", "1", "--max-steps", "20", "-q"]


def _one_line(err: str) -> bool:
    return len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_fifo_is_written_through_not_replaced(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader, so opening for writing does not block
    try:
        atomic_write(fifo, "hello\n")
        assert os.read(reader, 100) == b"hello\n"
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and [path.name for path in tmp_path.iterdir()] == ["pipe"]


def test_dev_null_stays_a_device() -> None:
    code, _, err = run_in_process(["refine", "sphere:0.05", *QUICK, "--json", os.devnull])
    assert code == EXIT_OK, err
    assert stat.S_ISCHR(os.lstat(os.devnull).st_mode)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_a_full_device_is_exit_5_and_stays_a_device() -> None:
    code, _, err = run_in_process(["refine", "sphere:0.05", *QUICK, "--json", "/dev/full"])
    assert code == EXIT_OUTPUT and _one_line(err) and "No space left" in err
    assert stat.S_ISCHR(os.lstat("/dev/full").st_mode)


def test_a_symlink_is_kept_and_its_target_written(tmp_path: Path) -> None:
    target = tmp_path / "real.json"
    target.write_text("old", encoding="utf-8")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    code, _, err = run_in_process(["refine", "sphere:0.05", *QUICK, "--json", str(link)])
    assert code == EXIT_OK, err
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert json.loads(target.read_text(encoding="utf-8"))["command"] == "refine"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["link.json", "real.json"]


def _spellings(path: Path) -> list[str]:
    link = path.parent / "alias"
    link.symlink_to(path)
    return [str(path), str(path.parent / "." / path.name), str(link), os.path.relpath(path)]


def test_an_output_that_is_the_input_mesh_is_refused_in_any_spelling(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import trimesh

    mesh = tmp_path / "box.stl"
    trimesh.creation.box((0.05, 0.05, 0.05)).export(mesh)
    before = mesh.read_bytes()
    monkeypatch.chdir(tmp_path)
    for spelling in _spellings(mesh):
        code, _, err = run_in_process(["refine", str(mesh), *QUICK, "--json", spelling])
        assert code == EXIT_USAGE and _one_line(err) and "is the input" in err, (spelling, err)
    assert mesh.read_bytes() == before


def test_check_refuses_to_overwrite_its_points_json(tmp_path: Path) -> None:
    points = tmp_path / "points.json"
    points.write_text("[[0.06, 0, 0], [-0.06, 0, 0]]", encoding="utf-8")
    code, _, err = run_in_process(["check", "sphere:0.05", "--points-json", str(points), "--json", str(tmp_path / "." / "points.json")])
    assert code == EXIT_USAGE and "is the input" in err and points.read_text(encoding="utf-8").startswith("[[0.06")


def test_json_equal_to_plot_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = run_in_process(["refine", "sphere:0.05", *QUICK, "--json", "out", "--plot", str(tmp_path / "out")])
    assert code == EXIT_USAGE and _one_line(err) and "one file" in err
    assert list(tmp_path.iterdir()) == []


def test_validate_refuses_to_overwrite_its_report(tmp_path: Path) -> None:
    report = tmp_path / "r.json"
    report.write_text("{}", encoding="utf-8")
    code, _, err = run_in_process(["validate", str(report), "--out", str(report)])
    assert code == EXIT_USAGE and "is the input" in err and report.read_text(encoding="utf-8") == "{}"


@pytest.mark.parametrize("name", ["x" * 300 + ".json", "/".join(["d" * 200] * 30) + "/r.json"], ids=["name", "path"])
def test_an_over_long_output_name_is_exit_5_with_the_reason(name: str) -> None:
    code, _, err = run_in_process(["refine", "sphere:0.05", *QUICK, "--json", name])
    assert code == EXIT_OUTPUT and _one_line(err) and "too long" in err


@pytest.mark.parametrize("name", ["sphere:" + "1" * 400, "x" * 400 + ".stl"], ids=["spec", "mesh file"])
def test_an_over_long_object_name_is_a_clear_input_error(name: str) -> None:
    code, _, err = run_in_process(["refine", name, *QUICK])
    assert code in (EXIT_USAGE, EXIT_INPUT) and _one_line(err) and "internal error" not in err


@pytest.mark.parametrize("number", [errno.ENOSPC, errno.EIO, errno.EACCES])
def test_a_failed_write_is_exit_5_and_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, number: int) -> None:
    def failing_write(self: Path, *args: Any, **kwargs: Any) -> None:
        raise OSError(number, os.strerror(number), str(self))

    monkeypatch.setattr(Path, "write_text", failing_write)
    code, _, err = run_in_process(["refine", "sphere:0.05", *QUICK, "--json", str(tmp_path / "r.json")])
    assert code == EXIT_OUTPUT and _one_line(err) and os.strerror(number) in err
    assert list(tmp_path.iterdir()) == []


def test_a_directory_in_place_of_the_target_is_exit_5(tmp_path: Path) -> None:
    with pytest.raises(IsADirectoryError), AtomicOutputs() as outputs:
        outputs.reserve(tmp_path / "sub").write_text("x", encoding="utf-8")
        (tmp_path / "sub").mkdir()
        outputs.commit()
    assert [path.name for path in tmp_path.iterdir()] == ["sub"]
