"""``check``'s input guards: --trial only with --points-json, and a bounded, shape-checked --points-json."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

import graspqp.app.commands.check as check
from graspqp.app.exits import EXIT_INPUT, EXIT_USAGE

from ..helpers import run_in_process


def _error(argv: list[str]) -> tuple[int, str]:
    code, _, err = run_in_process(["check", "sphere:0.05", *argv])
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and "internal error" not in err, err
    return code, err


def test_trial_next_to_points_is_refused() -> None:
    code, err = _error(["--points", "0.06,0,0", "-0.06,0,0", "--trial", "2"])
    assert code == EXIT_USAGE and "--trial" in err


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_a_device_is_not_read() -> None:
    code, err = _error(["--points-json", "/dev/zero"])
    assert code == EXIT_INPUT and "not a regular file" in err


def test_a_file_over_the_cap_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(check, "MAX_POINTS_JSON_BYTES", 16)
    big = tmp_path / "big.json"
    big.write_text(json.dumps([[0.06, 0, 0], [-0.06, 0, 0]]), encoding="utf-8")
    code, err = _error(["--points-json", str(big)])
    assert code == EXIT_INPUT and "larger than" in err


@pytest.mark.parametrize(
    "content, fragment",
    [
        ("[" * 10000 + "]" * 10000, "nested deeper"),
        (json.dumps({"command": "refine", "trials": 3}), "no list of trials"),
        (json.dumps({"command": "refine", "trials": [{"index": 0}]}), "no final contacts"),
        (json.dumps({"command": "refine", "trials": ["x"], "summary": {"best_trial": "0"}}), "no final contacts"),
        (json.dumps({"command": "refine", "trials": []}), "no trials"),
    ],
    ids=["deep", "trials a number", "no final", "string best trial", "empty"],
)
def test_a_report_of_the_wrong_shape_is_a_clear_input_error(tmp_path: Path, content: str, fragment: str) -> None:
    report = tmp_path / "r.json"
    report.write_text(content, encoding="utf-8")
    code, err = _error(["--points-json", str(report)])
    assert code == EXIT_INPUT and fragment in err
