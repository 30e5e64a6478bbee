"""Output files: refused before the run when unwritable, written together or not at all."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from graspqp.app.exits import EXIT_INTERNAL, EXIT_OUTPUT

from .helpers import PNG_SIGNATURE, run_in_process


def test_an_unwritable_output_is_refused_before_the_run(tmp_path: Path) -> None:
    code, _, err = run_in_process(["refine", "sphere:0.05", "--json", str(tmp_path / "missing" / "r.json")])
    assert code == EXIT_OUTPUT
    assert "does not exist" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "missing").exists()


@pytest.mark.parametrize(
    "failure, code",
    [(OSError("disk full"), EXIT_OUTPUT), (RuntimeError("boom"), EXIT_INTERNAL)],
    ids=["write error", "bug while drawing"],
)
def test_a_failure_while_writing_leaves_no_partial_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: Exception, code: int) -> None:
    import graspqp.app.plots

    def half_written(path: Path, *args: Any, **kwargs: Any) -> None:
        Path(path).write_bytes(PNG_SIGNATURE)  # a partial image, then the failure
        raise failure

    monkeypatch.setattr(graspqp.app.plots, "plot_refinement", half_written)
    code_seen, _, err = run_in_process(
        ["refine", "sphere:0.05", "--trials", "1", "--max-steps", "20", "--json", str(tmp_path / "r.json"), "--plot", str(tmp_path / "f.png")]
    )
    assert code_seen == code
    assert len(err.strip().splitlines()) == 1 and str(failure) in err
    assert list(tmp_path.iterdir()) == []
