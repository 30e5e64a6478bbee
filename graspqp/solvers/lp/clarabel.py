"""Clarabel (interior point), its native API, set up once per problem size.

Clarabel solves ``min ½xᵀPx + qᵀx  s.t.  A x + s = b,  s ∈ K``: here P = 0, the r+1
equalities use the zero cone and the M rows t − λᵢ ≤ 0 the non-negative cone. The solver
is built once per size with presolve off and ``input_sparse_dropzeros`` off (so W's
block keeps a fixed sparsity pattern even where an entry is 0) and afterwards only
receives the new values of A through ``update``. Clarabel prints by default: verbose off.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...optim.lp import LPProblem
from ..base import Backend, BackendAnswer
from . import SOLVER_TOL

__all__ = ["ClarabelLPBackend"]


class ClarabelLPBackend(Backend):
    """Clarabel's ``DefaultSolver``, updated in place between solves."""

    kind = "lp"
    requires = ("clarabel", "scipy")
    install = "clarabel scipy"
    name = "clarabel"

    def __init__(self) -> None:
        import clarabel

        self._clarabel = clarabel
        self._solvers: dict[tuple[int, int], tuple[Any, ...]] = {}

    def _settings(self) -> Any:
        settings = self._clarabel.DefaultSettings()
        settings.verbose = False
        settings.presolve_enable = False
        settings.input_sparse_dropzeros = False
        settings.tol_gap_abs = SOLVER_TOL
        settings.tol_gap_rel = SOLVER_TOL
        settings.tol_feas = SOLVER_TOL
        return settings

    def _solver(self, lp: LPProblem) -> tuple[Any, ...]:
        key = lp.A_eq.shape
        if key not in self._solvers:
            from scipy import sparse

            equalities, variables = key
            full = np.vstack([lp.A_eq, lp.A_ub])
            mask = full != 0
            mask[:equalities, : variables - 1] = True
            columns_first = np.nonzero(mask.T.ravel())[0]
            start = np.concatenate([[0], np.cumsum(mask.sum(axis=0))])
            index = np.nonzero(mask.T)[1]
            matrix = sparse.csc_matrix(
                (full.T.ravel()[columns_first], index, start), shape=full.shape
            )
            cones = [
                self._clarabel.ZeroConeT(equalities),
                self._clarabel.NonnegativeConeT(lp.A_ub.shape[0]),
            ]
            solver = self._clarabel.DefaultSolver(
                sparse.csc_matrix((variables, variables)),
                np.array(lp.c),
                matrix,
                np.concatenate([lp.b_eq, lp.b_ub]),
                cones,
                self._settings(),
            )
            self._solvers[key] = (solver, full, columns_first)
        return self._solvers[key]

    def solve(self, lp: LPProblem) -> BackendAnswer:
        solver, full, columns_first = self._solver(lp)
        equalities = lp.A_eq.shape[0]
        full[:equalities] = lp.A_eq
        solver.update(A=full.T.ravel()[columns_first])
        solution = solver.solve()
        status = str(solution.status)
        return BackendAnswer(
            x=np.array(solution.x),
            status=status,
            duals=np.array(solution.z[equalities:]),
            optimal=status == "Solved",
        )
