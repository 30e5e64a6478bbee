"""``python -m graspqp``: the ``mesh-grasp`` command (:func:`graspqp.app.cli.main`)."""

import sys

from .app.cli import main

sys.exit(main())
