"""The progress bar (tqdm): drawn on a terminal, silent off one, with --quiet, and for one trial."""

from __future__ import annotations

import argparse
import io

import pytest

from graspqp.app import cli
from graspqp.app.progress import BAR_WIDTH, Progress, progress_enabled

from .helpers import Terminal


def test_progress_bar_draws_only_when_enabled() -> None:
    stream = io.StringIO()
    bar = Progress(3, stream, enabled=True)
    bar.advance(2)
    assert "\r[" in stream.getvalue() and "2/3 trials" in stream.getvalue()
    bar.close()
    silent = io.StringIO()
    quiet = Progress(3, silent, enabled=False)
    quiet.advance(3)
    quiet.close()
    assert silent.getvalue() == ""


def test_the_bar_counts_to_its_total_and_is_erased_at_the_end() -> None:
    stream = io.StringIO()
    bar = Progress(4, stream, enabled=True, label="grasps")
    bar.advance(3)
    assert f"[{'#' * (BAR_WIDTH * 3 // 4)}{'-' * (BAR_WIDTH - BAR_WIDTH * 3 // 4)}] 3/4 grasps " in stream.getvalue()
    bar.advance(5)  # never past the total
    assert stream.getvalue().rsplit("\r[", 1)[1].startswith(f"{'#' * BAR_WIDTH}] 4/4 grasps ")
    bar.close()
    erased = stream.getvalue().rsplit("\r", 2)
    assert erased[-1] == "" and erased[-2].strip() == ""  # the last line is blanked, the cursor back at its start
    single = io.StringIO()
    one = Progress(1, single, enabled=True)  # a single trial gets no bar
    one.advance()
    one.close()
    assert single.getvalue() == "" and not one.enabled


@pytest.mark.parametrize("quiet, terminal, enabled", [(False, True, True), (True, True, False), (False, False, False)])
def test_enabled_only_on_a_terminal_without_quiet(quiet: bool, terminal: bool, enabled: bool) -> None:
    stream = Terminal() if terminal else io.StringIO()
    assert progress_enabled(argparse.Namespace(quiet=quiet), stream) is enabled


@pytest.mark.parametrize("quiet", [False, True], ids=["terminal", "terminal --quiet"])
def test_a_run_on_a_terminal_shows_the_bar_unless_quiet(quiet: bool) -> None:
    out, err = io.StringIO(), Terminal()
    argv = ["refine", "sphere:0.05", "--trials", "3", "--max-steps", "50"] + (["--quiet"] if quiet else [])
    assert cli.main(argv, out=out, err=err) == 0
    if quiet:
        assert err.getvalue() == ""
    else:
        assert "\r[" in err.getvalue() and "3/3 trials" in err.getvalue()
    assert "\r" not in out.getvalue()  # the table and summary stay clean


def test_a_run_off_a_terminal_writes_no_bar() -> None:
    out, err = io.StringIO(), io.StringIO()
    assert cli.main(["refine", "sphere:0.05", "--trials", "3", "--max-steps", "50"], out=out, err=err) == 0
    assert err.getvalue() == ""
