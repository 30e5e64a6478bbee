"""DAQP (dual active-set, dense) for the force-closure LP.

DAQP solves ``min ½xᵀHx + fᵀx  s.t.  blower ≤ A x ≤ bupper``. For an LP pass ``H = None``:
``daqp.solve`` then runs its proximal-point iterations on the LP (the default ``eps_prox``)
and returns an exact vertex. Passing a zero H instead, or using ``daqp.Model`` (whose
``setup`` rejects ``H = None`` in daqp 0.11), was measured here to give optima off by
up to 2e-10 or to fail, so this backend uses ``daqp.solve`` with H = None, reusing its
constraint buffers between calls.

The proximal outer loop's tolerance ``eta_prox`` is tightened to 1e-12: with the default,
a few LPs in a thousand stopped slightly short of the optimum.

Rows: the r+1 equalities (``sense`` 5) then the M rows t − λᵢ ≤ 0.
"""

from __future__ import annotations

from ctypes import c_int
from typing import Any

import numpy as np

from ...optim.lp import LPProblem
from ..base import Backend, BackendAnswer
from . import SOLVER_TOL

__all__ = ["DaqpLPBackend"]

_INF = 1e30
_EXIT_OPTIMAL = 1
# Convergence tolerance of the proximal-point outer loop. With daqp's default, 2 of 2000
# random 3-contact LPs ended 5e-8 short of the optimum (caught by the re-check's gap).
_ETA_PROX = 1e-12


class DaqpLPBackend(Backend):
    """DAQP through ``daqp.solve`` with H = None (LP mode)."""

    kind = "lp"
    requires = ("daqp",)
    name = "daqp"

    def __init__(self) -> None:
        import daqp

        self._daqp = daqp
        self._buffers: dict[tuple[int, int], tuple[Any, ...]] = {}

    def _workspace(self, lp: LPProblem) -> tuple[Any, ...]:
        key = lp.A_eq.shape
        if key not in self._buffers:
            equalities, variables = key
            rows = equalities + lp.A_ub.shape[0]
            a = np.zeros((rows, variables))
            a[equalities:] = lp.A_ub
            upper = np.concatenate([lp.b_eq, lp.b_ub])
            lower = np.concatenate([lp.b_eq, np.full(lp.A_ub.shape[0], -_INF)])
            sense = np.zeros(rows, dtype=c_int)
            sense[:equalities] = 5
            self._buffers[key] = (a, upper, lower, sense, np.array(lp.c))
        return self._buffers[key]

    def solve(self, lp: LPProblem) -> BackendAnswer:
        a, upper, lower, sense, cost = self._workspace(lp)
        equalities = lp.A_eq.shape[0]
        a[:equalities] = lp.A_eq
        x, _, exitflag, info = self._daqp.solve(
            None, cost, a, upper, lower, sense, primal_tol=SOLVER_TOL, eta_prox=_ETA_PROX
        )
        status = "optimal" if exitflag == _EXIT_OPTIMAL else f"exitflag {exitflag}"
        return BackendAnswer(
            x=x,  # daqp.solve returns fresh arrays: no copy needed
            status=status,
            duals=info["lam"][equalities:],
            optimal=exitflag == _EXIT_OPTIMAL,
        )
