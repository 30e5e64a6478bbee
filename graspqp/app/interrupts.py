"""SIGINT and SIGTERM during a ``mesh-grasp`` command: one cleanup path, never swallowed.

While a command runs, SIGINT raises KeyboardInterrupt and SIGTERM raises
:class:`~graspqp.app.exits.Terminated` (a KeyboardInterrupt subclass), so the ``with
AtomicOutputs()`` blocks remove their temporaries and nothing partial is written; the
command ends with one line and exit 130 or 143.

Some third-party imports (trimesh wraps its optional imports in ``except BaseException``)
swallow an exception raised inside them, so each signal is also *recorded*:
:func:`raise_if_signalled` re-raises a swallowed one, and is called before any output is
moved into place and after the command returns.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Any, Iterator

from .exits import Terminated

__all__ = ["handle_signals", "raise_if_signalled"]

_received: list[int] = []


def _interruption(signum: int) -> KeyboardInterrupt:
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def _record_and_raise(signum: int, frame: Any) -> None:
    _received.append(signum)
    raise _interruption(signum)


def raise_if_signalled() -> None:
    """Raise the interruption of a signal received during the command (if one was swallowed)."""
    if _received:
        raise _interruption(_received[0])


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
    previous = {number: signal.signal(number, _record_and_raise) for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        _received.clear()
