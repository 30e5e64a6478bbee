"""``mesh-grasp solvers``: the installed backends and the defaults, printed and as JSON."""

from __future__ import annotations

import json
from pathlib import Path

from graspqp.app.report import validate_report

from ..helpers import run


def test_solvers_lists_the_installed_backends_and_defaults(tmp_path: Path) -> None:
    result = run("solvers", "--json", "solvers.json", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "solvers.json").read_text())
    validate_report(report)
    from graspqp.closure import closure_backends
    from graspqp.solvers import available_solvers, default_solver

    assert report["qp"]["installed"] == list(available_solvers()) and report["qp"]["default"] == default_solver()
    assert report["lp"]["installed"] == list(closure_backends()) and report["lp"]["default"] in report["lp"]["installed"]
    assert f"{default_solver():<22} default" in result.stdout
