"""Old home of the ``mesh-grasp`` JSON report, kept for one release: use :mod:`graspqp.app.report`.

``graspqp.report.validate_report`` (named in the README) and ``python -m graspqp.report``
still work.
"""

from __future__ import annotations

from .app.report import *  # noqa: F401,F403  (the shim re-exports every public name)
from .app.report import __all__, schema_markdown

if __name__ == "__main__":
    print(schema_markdown(), end="")
