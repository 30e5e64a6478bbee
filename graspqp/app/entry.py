"""The ``mesh-grasp`` console script: signal handlers first, then the (numpy-importing) command line.

:mod:`graspqp.app.cli` imports numpy and the core at import time; a Ctrl-C or SIGTERM
arriving then, before :func:`~graspqp.app.cli.main` runs, would print a traceback or kill
the process without a word. This module imports only the exit codes, sets the handlers of
:mod:`~graspqp.app.interrupts` and imports the command line under them.
"""

from __future__ import annotations

import sys

from .exits import exit_for
from .interrupts import handle_signals

__all__ = ["main"]


def main() -> int:
    """``mesh-grasp``: :func:`graspqp.app.cli.main` with signals handled from the first moment."""
    try:
        with handle_signals():
            from .cli import main as run_command_line
    except KeyboardInterrupt as error:
        message, code = exit_for(error)
        print(f"mesh-grasp: error: {message}", file=sys.stderr)
        return code
    return run_command_line()


if __name__ == "__main__":
    sys.exit(main())
