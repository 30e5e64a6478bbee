"""Problems as plain arrays and graspqp's re-check of every answer; imports no solver.

* :mod:`.qp` — :class:`QPProblem`, the step QP (and its stacked form);
* :mod:`.lp` — :class:`LPProblem`, the force-closure LP;
* :mod:`.kkt` — the feasibility/optimality re-check of both;
* :mod:`.soften` — :func:`soften`, slack for rows that may conflict (:class:`SlackMap`);
* :mod:`.solution` — duals, checks, attempts and solutions; :mod:`.tolerance` — how strict.

Solving is :mod:`graspqp.solvers`' job.
"""

from .checked import check_lp_batch, check_qp, lp_accepted, lp_residuals
from .lp import LPProblem
from .qp import QPProblem, StackedRows
from .soften import SlackMap, SoftRowViolation, soften
from .solution import (
    RESIDUAL_NAMES,
    Attempt,
    LPCheck,
    LPResiduals,
    LPSolution,
    QPCheck,
    QPDuals,
    QPSolution,
    Solution,
)
from .tolerance import DEFAULT_LP_TOLERANCE, DEFAULT_TOLERANCE, MARGIN_TOL, RECHECK_TOL, LPTolerance, Tolerance

__all__ = [
    "DEFAULT_LP_TOLERANCE",
    "DEFAULT_TOLERANCE",
    "MARGIN_TOL",
    "RECHECK_TOL",
    "RESIDUAL_NAMES",
    "Attempt",
    "LPCheck",
    "LPProblem",
    "LPResiduals",
    "LPSolution",
    "LPTolerance",
    "QPCheck",
    "QPDuals",
    "QPProblem",
    "QPSolution",
    "SlackMap",
    "SoftRowViolation",
    "Solution",
    "StackedRows",
    "Tolerance",
    "check_lp_batch",
    "check_qp",
    "lp_accepted",
    "lp_residuals",
    "soften",
]
