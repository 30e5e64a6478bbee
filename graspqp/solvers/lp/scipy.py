"""HiGHS through ``scipy.optimize.linprog(method="highs")``: the reference, not the fast path.

linprog validates and converts its input on every call (about a millisecond here), but it
is the most widely trusted LP entry point, so tests compare every other backend with it.
"""

from __future__ import annotations

import numpy as np

from ...optim.lp import LPProblem
from ..base import Backend, BackendAnswer
from . import SOLVER_TOL

__all__ = ["ScipyLPBackend"]


class ScipyLPBackend(Backend):
    """``scipy.optimize.linprog`` with ``method="highs"``, all variables free."""

    kind = "lp"
    requires = ("scipy",)
    name = "scipy"

    def __init__(self) -> None:
        from scipy.optimize import linprog

        self._linprog = linprog
        self._options = {
            "primal_feasibility_tolerance": SOLVER_TOL,
            "dual_feasibility_tolerance": SOLVER_TOL,
        }

    def solve(self, lp: LPProblem) -> BackendAnswer:
        result = self._linprog(
            lp.c, A_ub=lp.A_ub, b_ub=lp.b_ub, A_eq=lp.A_eq, b_eq=lp.b_eq,
            bounds=(None, None), method="highs", options=self._options,
        )
        duals = None
        if result.x is not None and getattr(result, "ineqlin", None) is not None:
            duals = np.array(result.ineqlin.marginals)
        return BackendAnswer(
            x=None if result.x is None else np.array(result.x),
            status=f"status {result.status}: {result.message}",
            duals=duals,
            optimal=result.status == 0,
        )
