"""Old home of the ``mesh-grasp`` command, kept for one release: use :mod:`graspqp.app.cli`.

``graspqp.cli:main`` (the README's entry point) and ``python -m graspqp.cli`` still work;
the exit codes are :mod:`graspqp.app.exits`'.
"""

from __future__ import annotations

import sys

from .app import exits
from .app.cli import build_parser, main
from .app.exits import *  # noqa: F401,F403  (every exit code and CommandError)
from .app.loading import LoadedObject, load_object
from .app.progress import Progress
from .refinement.starts import gripper_starts

__all__ = [*exits.__all__, "LoadedObject", "Progress", "build_parser", "gripper_starts", "load_object", "main"]

if __name__ == "__main__":
    sys.exit(main())
