"""``python -m graspqp``: the ``mesh-grasp`` command (:mod:`graspqp.app.entry`, whose signal handlers come first)."""

import sys

from .app.entry import main

sys.exit(main())
