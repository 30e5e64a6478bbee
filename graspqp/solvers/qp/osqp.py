"""OSQP (ADMM) through its native Python API, set up once per structure and updated.

OSQP solves ``min ½xᵀPx + qᵀx  s.t.  l ≤ A x ≤ u`` — graspqp's stacked rows exactly
(A = C, l = lo, u = up), and its multipliers y follow graspqp's sign convention. P is
passed as its upper triangle; both matrices are stored with every entry (zeros too), so a
problem of the same shape is an in-place ``update(Px=, Ax=, q=, l=, u=)``.

Accuracy: OSQP's defaults (eps 1e-3) are off by up to 1e-2 on these problems. graspqp
uses eps_abs = eps_rel = 1e-9 and a larger iteration budget, which passes graspqp's
re-check on the benchmark problems (~100 iterations). Solution polishing is **off** by
default: OSQP 1.x prints "Polishing not needed - no active set detected at optimal point"
to stdout on every solve whose optimum has no active constraint, whatever ``verbose`` says
(osqp/osqp#785) — which is most steps of a control loop. Pass ``polishing=True`` to have it.

Warm start: OSQP starts from the previous (x, y) after an update. That cannot return a
stale point: every termination test is evaluated on the current data, and graspqp
re-checks the answer anyway. ``warm_start=False`` turns it off (cold start from zero).
"""

from __future__ import annotations

from time import perf_counter
from typing import Any

import numpy as np

from ...optim.qp import QPProblem
from ...optim.solution import QPDuals
from ._sparse import DensePattern, UpperPattern
from ..base import Backend, BackendAnswer

__all__ = ["OsqpQPBackend", "OSQP_SETTINGS"]

OSQP_SETTINGS: dict[str, Any] = {
    "eps_abs": 1e-9,
    "eps_rel": 1e-9,
    "polishing": False,  # see the module docstring (osqp/osqp#785)
    "max_iter": 20000,
    "verbose": False,
}


class OsqpQPBackend(Backend):
    """OSQP native with tight tolerances (keyword arguments override OSQP settings)."""

    requires = ("osqp", "scipy")
    install = "osqp scipy"
    name = "osqp"

    def __init__(self, *, warm_start: bool = True, **settings: Any) -> None:
        self.settings = {**OSQP_SETTINGS, **settings, "warm_starting": bool(warm_start)}
        self._solver: Any = None
        self._key: tuple[int, int] | None = None
        self._patterns: tuple[UpperPattern, DensePattern] | None = None

    def reset(self) -> None:
        self._solver = None
        self._key = None

    def solve(self, problem: QPProblem) -> BackendAnswer:
        import osqp

        start = perf_counter()
        st = problem.stacked
        key = (problem.n, st.C.shape[0])
        if key != self._key or self._solver is None:
            self._solver = None
            upper, dense = UpperPattern(problem.n), DensePattern(*st.C.shape)
            solver = osqp.OSQP()
            solver.setup(upper.csc(problem.P), problem.q, dense.csc(st.C), st.lo, st.up, **self.settings)
            self._solver, self._key, self._patterns = solver, key, (upper, dense)
        else:
            upper, dense = self._patterns
            self._solver.update(q=problem.q, l=st.lo, u=st.up, Px=upper.values(problem.P), Ax=dense.values(st.C))
        built = perf_counter()
        result = self._solver.solve(raise_error=False)
        solved = perf_counter()
        info = result.info
        status = str(info.status).lower()
        x = None if result.x is None else np.array(result.x, dtype=np.float64)
        duals = None
        if result.y is not None and len(result.y) == st.lo.shape[0]:
            duals = QPDuals(np.array(result.y, dtype=np.float64), st.n_box, st.n_ineq, st.n_eq)
        if info.status_val != 1:  # not "solved": start the next step cold
            self.reset()
        return BackendAnswer(
            x=x, status=status, duals=duals, build_time=built - start, solve_time=solved - built,
            iterations=int(info.iter), info={"polish": int(info.status_polish)},
        )
