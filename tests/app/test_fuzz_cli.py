"""Every option of every ``mesh-grasp`` subcommand x hostile values, run in-process.

The options are read from the parser itself, so a new option is fuzzed without a change
here. Each outcome must be a documented exit code (never 1, an internal error), exactly one
``mesh-grasp`` error line on stderr when it fails (only warnings or notes when it does not),
no traceback, no Python or numpy warning, no temporary or stray file (only the paths the
command line names), and a value outside an option's documented range (``parse.bounds`` of
its type, graspqp/_validate.py) is a usage error naming that option (exit 2).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import signal
import warnings
from pathlib import Path
from typing import Any, Iterator

import pytest

from graspqp.app import cli
from graspqp.app.exits import EXIT_CODES, EXIT_INTERNAL, EXIT_OK, EXIT_USAGE

#: The values every option gets: NaN, ±inf, 0, negative, huge (a float and an 85-digit integer), non-numeric, empty.
HOSTILE = ["nan", "inf", "-inf", "0", "-1", "1e308", "1" * 85, "abc", ""]
#: A cheap valid run of each subcommand; the option under test replaces its own value here.
BASE = {
    "refine": ["refine", "sphere:0.05", "--finger-radius", "0", "--trials", "1", "--max-steps", "3", "--quiet"],
    "check": ["check", "sphere:0.05", "--finger-radius", "0", "--points", "0.05,0,0", "-0.05,0,0", "--quiet"],
    "solvers": ["solvers"],
    "bench": ["bench", "--problems", "1", "--repeats", "1", "--lp-grasps", "0", "--backend", "daqp", "--quiet"],
    "dataset": ["dataset", "sphere:0.05", "--out", "dataset", "--trials", "1", "--max-steps", "3", "--workers", "0",
                "--quiet"],
    "validate": ["validate", "REPORT", "--trials", "0", "--quiet"],
    "hand check": ["hand", "check", "barrett", "--trials", "1", "--max-steps", "3"],
}
#: Option types whose value names a file or folder the command may create (what it may leave behind).
OUTPUT_OPTIONS = {"--json", "--plot", "--out"}
WATCHDOG_SECONDS = 300  # a hang becomes a failure (SIGALRM), not a stuck suite; never a timing check


def _subparsers(parser: argparse.ArgumentParser | None = None, prefix: str = "") -> dict[str, argparse.ArgumentParser]:
    """Every leaf command by its words ("refine", "hand check"), nested subcommands included."""
    parser = parser or cli.build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    leaves: dict[str, argparse.ArgumentParser] = {}
    for name, sub in action.choices.items():
        words = f"{prefix}{name}"
        if any(isinstance(a, argparse._SubParsersAction) for a in sub._actions):
            leaves.update(_subparsers(sub, words + " "))
        else:
            leaves[words] = sub
    return leaves


def _options() -> list[tuple[str, argparse.Action]]:
    return [(command, action) for command, sub in _subparsers().items() for action in sub._actions
            if not isinstance(action, argparse._HelpAction)]


def _case_id(command: str, action: argparse.Action) -> str:
    return f"{command}:{action.option_strings[0] if action.option_strings else action.dest}"


OPTIONS = _options()


def test_every_subcommand_has_a_base_run() -> None:
    assert {words.split()[0] for words in _subparsers()} == set(cli.COMMANDS)
    assert set(_subparsers()) == set(BASE)


def _argv(command: str, action: argparse.Action, value: str | None, report: Path) -> list[str]:
    argv = [str(report) if token == "REPORT" else token for token in BASE[command]]
    words = len(command.split())
    if not action.option_strings:  # the positional (OBJECT, REPORT.json, INPUT, MODEL): as its own token after "--"
        return [*argv[:words], *argv[words + 1:], "--", value]
    option = action.option_strings[0]
    if option in argv:  # drop the base run's own value of this option
        index = argv.index(option)
        end = index + 1
        while end < len(argv) and not argv[end].startswith("--"):
            end += 1
        del argv[index:end]
    if value is None:
        return argv + [option]
    if option == "--points":
        return argv + [option, value, "-0.05,0,0"]
    return argv + [f"{option}={value}"]


def _valid(action: argparse.Action, value: str) -> bool | None:
    """Whether the parser must accept ``value`` (None: the parser cannot tell, e.g. a path)."""
    if action.choices is not None:
        return value in [str(choice) for choice in action.choices]
    bounds = getattr(action.type, "bounds", None)
    if bounds is None:
        return None
    low, high, above, integer = bounds
    try:
        number: float = int(value) if integer else float(value)
    except ValueError:
        return False
    finite = integer or math.isfinite(number)
    return finite and low <= number <= high and not (above and number == low)


@contextlib.contextmanager
def _watchdog() -> Iterator[None]:
    def expire(signum: int, frame: Any) -> None:
        raise TimeoutError(f"no answer in {WATCHDOG_SECONDS} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(WATCHDOG_SECONDS)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture(scope="module")
def report_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("report") / "report.json"
    code = cli.main(["refine", "sphere:0.05", "--finger-radius", "0", "--trials", "2", "--max-steps", "30", "--quiet",
                     "--json", str(path)], out=io.StringIO(), err=io.StringIO())
    assert code == EXIT_OK and path.is_file()
    return path


@pytest.fixture
def cheap_figures(monkeypatch: pytest.MonkeyPatch) -> None:
    """--plot writes a stand-in figure: what is fuzzed is the path, not matplotlib's drawing."""
    from graspqp.app import plots

    def stand_in(path: Any, *args: Any, **kwargs: Any) -> None:
        Path(path).write_bytes(b"\x89PNG stand-in")

    monkeypatch.setattr(plots, "plot_refinement", stand_in)
    monkeypatch.setattr(plots, "plot_grasp", stand_in)


def run_in_process(argv: list[str]) -> tuple[int, str, str, list[str]]:
    """(exit code, stdout, stderr, warnings) of ``mesh-grasp argv`` run by :func:`cli.main`."""
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stderr(err), _watchdog():
        warnings.simplefilter("always")
        code = cli.main(argv, out=out, err=err)
    return code, out.getvalue(), err.getvalue(), [f"{w.category.__name__}: {w.message}" for w in caught]


def check_outcome(argv: list[str], code: int, err: str, caught: list[str], directory: Path, allowed: set[str]) -> None:
    """The outcome rules of every fuzz case (see the module docstring)."""
    lines = [line for line in err.splitlines() if line.strip()]
    assert code in EXIT_CODES and code != EXIT_INTERNAL, (argv, code, err)
    assert "Traceback" not in err and not caught, (argv, err, caught)
    if code == EXIT_OK:
        assert all(line.startswith(("mesh-grasp: warning:", "mesh-grasp: note:")) for line in lines), (argv, err)
    else:
        assert len(lines) == 1 and lines[0].startswith("mesh-grasp") and "error:" in lines[0], (argv, err)
    left = {path.relative_to(directory).parts[0] for path in directory.rglob("*")}
    assert not any(".tmp" in name or name.startswith(".") and name != "." for name in left), (argv, left)
    assert left <= allowed, (argv, left - allowed)


@pytest.mark.parametrize("command,action", OPTIONS, ids=[_case_id(c, a) for c, a in OPTIONS])
def test_option_with_hostile_values(command: str, action: argparse.Action, report_file: Path, tmp_path: Path,
                                    monkeypatch: pytest.MonkeyPatch, cheap_figures: None) -> None:
    values: list[str | None] = [None] if action.nargs == 0 else list(HOSTILE)
    for index, value in enumerate(values):
        directory = tmp_path / f"case{index}"
        directory.mkdir()
        monkeypatch.chdir(directory)
        argv = _argv(command, action, value, report_file)
        code, _, err, caught = run_in_process(argv)
        named = {value} if value and action.option_strings and action.option_strings[0] in OUTPUT_OPTIONS else set()
        if command == "dataset" and action.option_strings[:1] != ["--out"]:
            named.add("dataset")
        check_outcome(argv, code, err, caught, directory, named)
        valid = None if value is None else _valid(action, value)
        option = action.option_strings[0] if action.option_strings else None
        if valid is False:
            assert code == EXIT_USAGE and option in err, (argv, code, err)
        elif valid is True:
            assert f"argument {option}" not in err, (argv, err)  # never a parser error for a value in range
