"""``mesh-grasp bench --json``: the report matches its documented schema (docs/json_schema.md).

The command's table, options and exit codes are tested with graspqp.bench (tests/bench/test_quick.py).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from graspqp.app.report import SchemaError, validate_report

from ..helpers import run_in_process


def test_the_bench_report_matches_its_schema(tmp_path: Path) -> None:
    path = tmp_path / "bench.json"
    code, out, err = run_in_process(
        ["bench", "--problems", "1", "--repeats", "1", "--lp-grasps", "2", "--backend", "daqp", "--json", str(path), "--quiet"]
    )
    assert code == 0, err
    assert len(out.splitlines()) == 1 and "QP runs on" in out  # --quiet: the summary line only
    report = json.loads(path.read_text())
    validate_report(report)
    assert report["command"] == "bench" and report["qp"][0]["backend"] == "daqp"
    assert math.isfinite(report["wall_time"]) and report["lp"] and report["lp_sets"]
    name = next(iter(report["problem_sets"]))
    report["problem_sets"][name]["problems"] = "1"  # a map's values are checked too
    with pytest.raises(SchemaError, match=rf"\$\.problem_sets\.{name}\.problems: expected integer"):
        validate_report(report)
    del report["qp"][0]["per_set"]
    report["problem_sets"][name]["problems"] = 1
    with pytest.raises(SchemaError, match=r"\$\.qp\[0\]: missing required field 'per_set'"):
        validate_report(report)
