"""HiGHS through highspy directly (primal simplex), one solver object reused for every LP.

The constraint matrix [A_eq; A_ub] is passed column-wise with a fixed sparsity pattern
per problem size (W's block stored dense, explicit zeros included), so each solve only
refills the values. Options that matter for speed on LPs this small (measured here on
random 3-contact LPs, 25 variables and 31 rows): ``presolve = "off"`` (1.2 ms → 0.55 ms
a solve) and ``simplex_strategy = 4``, primal simplex (→ 0.35 ms). ``threads`` is left
alone: HiGHS keeps one thread pool per process, and an instance asking for another thread
count than the pool already running (e.g. after a qpsolvers "highs" QP) returns from every
``run()`` without solving, status "Not Set" (the re-check rejected those answers).
The raw ``highspy._core._Highs`` is used when present because the ``highspy.Highs``
wrapper prints a banner when constructed.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...optim.lp import LPProblem
from ..base import Backend, BackendAnswer
from . import SOLVER_TOL

__all__ = ["HighspyLPBackend"]


def _new_highs() -> Any:
    try:
        from highspy import _core

        return _core._Highs()
    except (ImportError, AttributeError):  # pragma: no cover - depends on highspy's layout
        import highspy

        return highspy.Highs()


class HighspyLPBackend(Backend):
    """HiGHS via highspy's own API (``passModel`` + ``run``)."""

    kind = "lp"
    requires = ("highspy",)
    name = "highspy"

    def __init__(self) -> None:
        import highspy

        self._optimal = highspy.HighsModelStatus.kOptimal
        self._inf = highspy.kHighsInf
        self._highs = _new_highs()
        for option, value in (
            ("output_flag", False),
            ("presolve", "off"),
            ("simplex_strategy", 4),
            ("primal_feasibility_tolerance", SOLVER_TOL),
            ("dual_feasibility_tolerance", SOLVER_TOL),
        ):
            self._highs.setOptionValue(option, value)
        self._patterns: dict[tuple[int, int], tuple[Any, ...]] = {}

    def _pattern(self, lp: LPProblem) -> tuple[Any, ...]:
        key = lp.A_eq.shape
        if key not in self._patterns:
            equalities, variables = key
            full = np.vstack([lp.A_eq, lp.A_ub])
            mask = full != 0
            mask[:equalities, : variables - 1] = True  # W and the 1ᵀ row: dense
            columns_first = np.nonzero(mask.T.ravel())[0]
            start = np.concatenate([[0], np.cumsum(mask.sum(axis=0))]).astype(np.int32)
            index = np.nonzero(mask.T)[1].astype(np.int32)
            inequalities = lp.A_ub.shape[0]
            self._patterns[key] = (
                full,
                columns_first,
                start,
                index,
                np.array(lp.c),
                np.full(variables, -self._inf),
                np.full(variables, self._inf),
                np.concatenate([lp.b_eq, np.full(inequalities, -self._inf)]),
                np.concatenate([lp.b_eq, lp.b_ub]),
                np.zeros(variables, dtype=np.int32),
            )
        return self._patterns[key]

    def solve(self, lp: LPProblem) -> BackendAnswer:
        full, columns_first, start, index, cost, col_lo, col_up, row_lo, row_up, integrality = (
            self._pattern(lp)
        )
        equalities, variables = lp.A_eq.shape
        full[:equalities] = lp.A_eq
        values = full.T.ravel()[columns_first]
        highs = self._highs
        highs.passModel(
            variables, full.shape[0], values.size, 1, 1, 0.0,
            cost, col_lo, col_up, row_lo, row_up, start, index, values, integrality,
        )
        highs.run()
        status = highs.getModelStatus()
        solution = highs.getSolution()
        return BackendAnswer(
            x=np.array(solution.col_value),
            status=highs.modelStatusToString(status),
            duals=np.array(solution.row_dual[equalities:]),
            optimal=status == self._optimal,
        )
