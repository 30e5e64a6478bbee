"""Deprecated: the QP problem and its re-check moved to :mod:`graspqp.optim`.

``graspqp.qp`` re-exports the names it held for one release; import them from
:mod:`graspqp.optim` (or from :mod:`graspqp`) instead.
"""

from .optim import (
    DEFAULT_TOLERANCE,
    Attempt,
    QPCheck,
    QPDuals,
    QPProblem,
    QPSolution,
    SlackMap,
    SoftRowViolation,
    StackedRows,
    Tolerance,
    soften,
)

__all__ = [
    "DEFAULT_TOLERANCE",
    "Attempt",
    "QPCheck",
    "QPDuals",
    "QPProblem",
    "QPSolution",
    "SlackMap",
    "SoftRowViolation",
    "StackedRows",
    "Tolerance",
    "soften",
]
