"""SIGINT and SIGTERM at several moments, a closed stdout: exit 130/143/141, one line, nothing left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspqp.app.exits import EXIT_BROKEN_PIPE, EXIT_INTERRUPTED, EXIT_TERMINATED, Terminated, exit_for
from graspqp.app.interrupts import handle_signals, raise_if_signalled

REPO = Path(__file__).resolve().parents[2]
#: Long enough to be interrupted (towel roll, many trials); never run to the end.
LONG_RUN = ["refine", "towel_roll", "--trials", "3000", "--json", "out.json", "--plot", "out.png", "-q"]
EXPECTED = {signal.SIGINT: (EXIT_INTERRUPTED, "interrupted"), signal.SIGTERM: (EXIT_TERMINATED, "terminated")}


def _start(directory: Path, argv: list[str]) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    # python -m graspqp: graspqp.app.entry, as the console script (its handlers come first)
    return subprocess.Popen([sys.executable, "-m", "graspqp", *argv], cwd=directory, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_handlers(process: subprocess.Popen[str]) -> subprocess.Popen[str]:
    """The process once graspqp.app.entry's handlers are in (SIGTERM caught), while it still imports numpy and the core."""
    while process.poll() is None and not _catches(process.pid, signal.SIGTERM):
        time.sleep(0.002)
    return process


def _catches(pid: int, number: signal.Signals) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = next(int(line.split()[1], 16) for line in status.splitlines() if line.startswith("SigCgt:"))
    return bool(caught >> (int(number) - 1) & 1)


def _wait_for_refinement(directory: Path) -> subprocess.Popen[str]:
    """A long run, once it is refining (more than a second of CPU used)."""
    process = _start(directory, LONG_RUN)
    while process.poll() is None and not _refining(process):
        time.sleep(0.05)
    return process


def _refining(process: subprocess.Popen[str]) -> bool:
    # The refinement loop is running once the process has used a second of CPU (imports take less).
    try:
        fields = Path(f"/proc/{process.pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK") > 1.0


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to see the run refining")
@pytest.mark.parametrize("number", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("moment", ["as the entry's handlers install", "inside the imports", "during refinement"])
def test_a_signal_stops_the_run_with_one_line_and_no_files(tmp_path: Path, number: signal.Signals, moment: str) -> None:
    if moment == "during refinement":
        process = _wait_for_refinement(tmp_path)
    else:
        process = _wait_for_handlers(_start(tmp_path, LONG_RUN))
        if moment == "inside the imports":
            time.sleep(0.1)  # numpy, the core, main's own handlers going in: wherever it is now
    process.send_signal(number)
    try:
        _, stderr = process.communicate(timeout=60)
    finally:
        process.kill()  # never left running, whatever happened
    code, word = EXPECTED[number]
    assert process.returncode == code, stderr
    lines = stderr.strip().splitlines()
    if moment == "inside the imports":
        # A third-party import interrupted may print a line of its own first (rtree's library finder
        # does); graspqp's is the last, and Python reported no dropped exception or traceback.
        assert lines[-1:] == [f"mesh-grasp: error: {word}"], stderr
        assert not any("Traceback" in line or "Exception ignored" in line for line in lines), stderr
    else:
        assert lines == [f"mesh-grasp: error: {word}"]
    assert list(tmp_path.iterdir()) == []


def test_a_signal_swallowed_by_a_library_still_ends_the_run() -> None:
    with handle_signals():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)  # the handler raises here
        except KeyboardInterrupt:
            pass  # as trimesh's optional imports swallow it
        with pytest.raises(Terminated):
            raise_if_signalled()
    raise_if_signalled()  # outside the block: forgotten


def test_terminated_is_a_keyboard_interrupt_with_its_own_code() -> None:
    assert issubclass(Terminated, KeyboardInterrupt)
    assert exit_for(Terminated()) == ("terminated", EXIT_TERMINATED)
    assert exit_for(KeyboardInterrupt()) == ("interrupted", EXIT_INTERRUPTED)


def test_a_closed_stdout_ends_quietly(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    command = [sys.executable, "-m", "graspqp.app.cli", "refine", "sphere:0.05", "--trials", "40", "--max-steps", "20"]
    process = subprocess.Popen(command, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdout is not None
    process.stdout.readline()
    process.stdout.close()  # as `| head -1` does
    try:
        stderr = process.stderr.read().decode() if process.stderr else ""
        process.wait(timeout=60)
    finally:
        process.kill()
    assert process.returncode in (0, EXIT_BROKEN_PIPE) and stderr == ""


def test_a_signal_in_the_import_locks_callback_is_sent_again_and_raised_outside_it() -> None:
    from types import SimpleNamespace

    from graspqp.app.interrupts import _record_and_raise, received_interruption

    lock_callback = SimpleNamespace(f_code=SimpleNamespace(co_filename="<frozen importlib._bootstrap>", co_name="cb"))
    with handle_signals():
        _record_and_raise(signal.SIGINT, lock_callback)  # recorded, not raised: Python would drop it there
        assert isinstance(received_interruption(), KeyboardInterrupt)
        with pytest.raises(KeyboardInterrupt):
            time.sleep(1)  # the signal comes again 10 ms later and is raised here
    assert received_interruption() is None  # outside the block: forgotten


def test_an_error_after_a_signal_ends_the_run_as_interrupted(monkeypatch: pytest.MonkeyPatch) -> None:
    import io

    from graspqp.app import cli

    def turned_into_a_type_error(*_: object) -> int:  # as a library that wraps the KeyboardInterrupt it got
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)
        except KeyboardInterrupt:
            raise TypeError("unsupported operand type(s)") from None
        return 0

    monkeypatch.setattr(cli, "command_runner", lambda name: turned_into_a_type_error)
    err = io.StringIO()
    assert cli.main(["solvers"], out=io.StringIO(), err=err) == EXPECTED[signal.SIGTERM][0]
    assert err.getvalue().strip() == f"mesh-grasp: error: {EXPECTED[signal.SIGTERM][1]}"
