"""Deprecated: the QP problem and its re-check moved to :mod:`graspqp.optim`.

``graspqp.qp`` re-exports the names it held for one release; import them from
:mod:`graspqp.optim` (or from :mod:`graspqp`) instead.
"""

import warnings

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

warnings.warn(
    "graspqp.qp is deprecated and will be removed in the next release; import QPProblem, soften, "
    "Tolerance, ... from graspqp.optim (or graspqp) instead",
    DeprecationWarning,
    stacklevel=2,
)
