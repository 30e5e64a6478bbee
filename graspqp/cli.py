"""Old home of the ``mesh-grasp`` command, kept for one release: use :mod:`graspqp.app.cli`.

``graspqp.cli:main`` (the README's entry point) and ``python -m graspqp.cli`` still work.
"""

from __future__ import annotations

import sys

from .app.cli import build_parser, main
from .app.exits import (
    EXIT_CODES,
    EXIT_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_OUTPUT,
    EXIT_SOLVER,
    EXIT_USAGE,
    CommandError,
)
from .app.loading import LoadedObject, load_object
from .app.progress import Progress
from .app.starts import gripper_starts

__all__ = [
    "EXIT_CODES",
    "EXIT_OK",
    "EXIT_INTERNAL",
    "EXIT_USAGE",
    "EXIT_INPUT",
    "EXIT_SOLVER",
    "EXIT_OUTPUT",
    "EXIT_INTERRUPTED",
    "CommandError",
    "LoadedObject",
    "Progress",
    "build_parser",
    "gripper_starts",
    "load_object",
    "main",
]

if __name__ == "__main__":
    sys.exit(main())
