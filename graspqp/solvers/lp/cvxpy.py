"""cvxpy, with W as a parameter so each problem size is compiled once (DPP).

    maximise t  s.t.  W λ = 0,  1ᵀλ = 1,  λ ≥ t

cvxpy picks its own LP solver (Clarabel or HiGHS when installed); the answer records which.
Import cost (~1.3 s) is paid on first use only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...optim.lp import LPProblem
from ..base import Backend, BackendAnswer

__all__ = ["CvxpyLPBackend"]


class CvxpyLPBackend(Backend):
    """cvxpy problem per size, re-solved with a new parameter value."""

    kind = "lp"
    requires = ("cvxpy",)
    install = "graspqp[cvxpy]"
    name = "cvxpy"

    def __init__(self) -> None:
        import cvxpy

        self._cp = cvxpy
        self._problems: dict[tuple[int, int], tuple[Any, ...]] = {}

    def _problem(self, lp: LPProblem) -> tuple[Any, ...]:
        key = lp.wrench.shape
        if key not in self._problems:
            cp = self._cp
            wrench = cp.Parameter(key)
            weights = cp.Variable(key[1])
            margin = cp.Variable()
            bound = weights >= margin
            problem = cp.Problem(
                cp.Maximize(margin), [wrench @ weights == 0, cp.sum(weights) == 1, bound]
            )
            self._problems[key] = (problem, wrench, weights, margin, bound)
        return self._problems[key]

    def solve(self, lp: LPProblem) -> BackendAnswer:
        problem, wrench, weights, margin, bound = self._problem(lp)
        wrench.value = lp.wrench
        try:
            problem.solve(warm_start=False)
        except self._cp.error.SolverError as error:
            return BackendAnswer(x=None, status=f"error: {error}", optimal=False)
        status = str(problem.status)
        solver = problem.solver_stats.solver_name if problem.solver_stats else "?"
        if weights.value is None or margin.value is None:
            return BackendAnswer(x=None, status=f"{status} ({solver})", optimal=False)
        x = np.append(weights.value, margin.value)
        duals = None if bound.dual_value is None else np.array(bound.dual_value, dtype=float)
        return BackendAnswer(x=x, status=f"{status} ({solver})", duals=duals, optimal=status == self._cp.OPTIMAL)
