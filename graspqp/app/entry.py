"""The ``mesh-grasp`` program: signal handlers first, then the command line.

The console script (``mesh-grasp = "graspqp.app.entry:main"``) and ``python -m graspqp``
import this module before anything heavy. Its first statements install SIGINT and SIGTERM
handlers that end the process at once with the command's own line and exit code
(``mesh-grasp: error: interrupted``, 130; ``terminated``, 143): during the imports nothing
has been started that would need cleaning up. While a command runs, :func:`main`'s own
handlers (:mod:`graspqp.app.interrupts`: temporaries removed, nothing written) replace them,
and hand them back when it returns. Only Python's own start-up, before this module, keeps
Python's default handling.

Importing this module installs the handlers: import :mod:`graspqp.app.cli` for the parser
and ``main`` without them.
"""

from __future__ import annotations

import os
import signal

from .exits import Terminated, exit_for


def _exit_now(signum: int, frame: object) -> None:
    """One line on stderr and the exit code of the interruption, without unwinding the imports."""
    message, code = exit_for(Terminated() if signum == signal.SIGTERM else KeyboardInterrupt())
    os.write(2, f"mesh-grasp: error: {message}\n".encode())
    os._exit(code)


for _number in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_number, _exit_now)

import sys  # noqa: E402  (after the handlers, on purpose)

from .cli import main as _cli_main  # noqa: E402  (the parser: numpy and the core load when a command runs)

__all__ = ["main"]


def main() -> int:
    """``mesh-grasp`` with ``sys.argv[1:]`` (:func:`graspqp.app.cli.main`); the exit code."""
    return _cli_main(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
