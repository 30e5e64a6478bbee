"""SIGINT and SIGTERM during a ``mesh-grasp`` command: one cleanup path, never swallowed.

While a command runs, SIGINT raises KeyboardInterrupt and SIGTERM raises
:class:`~graspqp.app.exits.Terminated` (a KeyboardInterrupt subclass), so the ``with
AtomicOutputs()`` blocks remove their temporaries and nothing partial is written; the
command ends with one line and exit 130 or 143.

Some third-party imports (trimesh wraps its optional imports in ``except BaseException``)
swallow an exception raised inside them, so each signal is also *recorded*:
:func:`raise_if_signalled` re-raises a swallowed one, and is called before any output is
moved into place and after the command returns. A signal that lands inside importlib's own
frame where a raised exception is printed as "Exception ignored" and dropped (the import lock's
weakref callback) is recorded and raised 10 ms later (a SIGALRM timer), so it is raised in the
importing code instead; and a command that ends with any exception after a signal ends as that signal's
interruption (a library may turn the KeyboardInterrupt it got into another error).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Any, Iterator

from .exits import Terminated

__all__ = ["handle_signals", "raise_if_signalled", "received_interruption"]

_received: list[int] = []


def _interruption(signum: int) -> KeyboardInterrupt:
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


#: importlib's import-lock weakref callback: an exception raised there is printed as "Exception
#: ignored" and dropped, so a signal landing in it is raised again a moment later, from SIGALRM.
_DROPPING_FRAME = ("<frozen importlib._bootstrap>", "cb")
#: Seconds before such a signal is raised again.
_RETRY_DELAY = 0.01
_raised: list[bool] = []


def _dropped_there(frame: Any) -> bool:
    return frame is not None and (frame.f_code.co_filename, frame.f_code.co_name) == _DROPPING_FRAME


def _record_and_raise(signum: int, frame: Any) -> None:
    _received.append(signum)
    _raise_unless_dropped(signum, frame)


def _raise_unless_dropped(signum: int, frame: Any) -> None:
    if _dropped_there(frame):
        signal.setitimer(signal.ITIMER_REAL, _RETRY_DELAY)  # SIGALRM: _retry, in the main thread
        return
    _raised.append(True)
    raise _interruption(signum)


def _retry(signum: int, frame: Any) -> None:
    # SIGALRM's own number is not the interruption's: raise the signal that was dropped.
    if _received and not _raised:
        _raise_unless_dropped(_received[-1], frame)


def received_interruption() -> KeyboardInterrupt | None:
    """The interruption of the first signal received during the command, or None."""
    return _interruption(_received[0]) if _received else None


def raise_if_signalled() -> None:
    """Raise the interruption of a signal received during the command (if one was swallowed)."""
    interruption = received_interruption()
    if interruption is not None:
        _raised.append(True)
        raise interruption


@contextlib.contextmanager
def handle_signals() -> Iterator[None]:
    """SIGINT and SIGTERM raise (and are recorded) inside the block; the old handlers come back after.

    SIGINT's handler is installed too because a shell starts background jobs with SIGINT
    ignored. Outside the main thread (where Python cannot set handlers) nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    _raised.clear()
    previous = {number: signal.signal(number, _record_and_raise) for number in (signal.SIGINT, signal.SIGTERM)}
    previous[signal.SIGALRM] = signal.signal(signal.SIGALRM, _retry)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        for number, handler in previous.items():
            signal.signal(number, handler)
        _received.clear()
        _raised.clear()
