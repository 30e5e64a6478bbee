"""Clarabel (interior point) through its native Python API, set up once and updated.

Clarabel solves ``min ½xᵀPx + qᵀx  s.t.  A x + s = b,  s ∈ K``. graspqp's stacked rows
``lo ≤ C x ≤ up`` become: the equality rows in the zero cone, then ``C_i x ≤ up_i`` for
every finite upper side and ``−C_i x ≤ −lo_i`` for every finite lower side in the
nonnegative cone (infinite sides are left out: an interior-point method cannot carry
a 1e30 row). Its multipliers z ≥ 0 map back as y_i = z (upper side, equality) and
y_i = −z (lower side).

Clarabel prints a banner and an iteration log by default (verbose off here) and wants P as
its upper triangle in CSC. In-place data updates need presolve and structural-zero
dropping off, so both matrices are stored with every entry and presolve is disabled; the
solver is rebuilt only when the shape or the pattern of infinite bounds changes.
Tolerances: gap 1e-18 absolute and 1e-12 relative, feasibility 1e-12 (defaults 1e-8).
Step objectives are tiny (squared displacements in metres: ~1e-7 on the recorded towel-roll
steps), so gaps of 1e-10 left 8 of those 48 answers ~1e-4 suboptimal relative to the
objective, which graspqp's re-check rejects; with these settings all pass, and the
interior-point method's fast final convergence makes them cost little extra.
"""

from __future__ import annotations

from time import perf_counter
from typing import Any

import numpy as np

from ...optim.qp import QPProblem
from ...optim.solution import QPDuals
from ._sparse import DensePattern, UpperPattern
from ..base import Backend, BackendAnswer

__all__ = ["ClarabelQPBackend", "CLARABEL_SETTINGS"]

CLARABEL_SETTINGS: dict[str, Any] = {
    "verbose": False,
    "presolve_enable": False,
    "input_sparse_dropzeros": False,
    "tol_gap_abs": 1e-18,
    "tol_gap_rel": 1e-12,
    "tol_feas": 1e-12,
    "tol_ktratio": 1e-10,
}


class _Layout:
    """Which stacked rows go where in Clarabel's (zero cone; nonnegative cone) rows."""

    def __init__(self, problem: QPProblem) -> None:
        st = problem.stacked
        k = st.lo.shape[0]
        is_eq = np.zeros(k, dtype=bool)
        is_eq[st.n_box + st.n_ineq :] = True
        self.eq = np.flatnonzero(is_eq)
        self.upper = np.flatnonzero(~is_eq & np.isfinite(st.up))
        self.lower = np.flatnonzero(~is_eq & np.isfinite(st.lo))
        self.rows = np.concatenate([self.eq, self.upper, self.lower])
        self.sign = np.concatenate([np.ones(self.eq.size + self.upper.size), -np.ones(self.lower.size)])
        self.key = (problem.n, k, self.eq.tobytes(), self.upper.tobytes(), self.lower.tobytes())
        self.upper_pattern = UpperPattern(problem.n)
        self.dense_pattern = DensePattern(self.rows.size, problem.n)

    def matrix(self, problem: QPProblem) -> np.ndarray:
        return problem.stacked.C[self.rows] * self.sign[:, None]

    def rhs(self, problem: QPProblem) -> np.ndarray:
        st = problem.stacked
        return np.concatenate([st.up[self.eq], st.up[self.upper], -st.lo[self.lower]])

    def duals(self, problem: QPProblem, z: np.ndarray) -> QPDuals:
        st = problem.stacked
        y = np.zeros(st.lo.shape[0])
        np.add.at(y, self.rows, z * self.sign)
        return QPDuals(y, st.n_box, st.n_ineq, st.n_eq)


class ClarabelQPBackend(Backend):
    """Clarabel native with verbose off (keyword arguments override Clarabel settings)."""

    requires = ("clarabel", "scipy")
    install = "clarabel scipy"
    name = "clarabel"

    def __init__(self, **settings: Any) -> None:
        self.settings = {**CLARABEL_SETTINGS, **settings}
        self._solver: Any = None
        self._layout: _Layout | None = None

    def reset(self) -> None:
        self._solver = None
        self._layout = None

    def _make_settings(self) -> Any:
        import clarabel

        settings = clarabel.DefaultSettings()
        for key, value in self.settings.items():
            setattr(settings, key, value)
        return settings

    def solve(self, problem: QPProblem) -> BackendAnswer:
        import clarabel

        start = perf_counter()
        layout = self._layout
        if layout is None or self._solver is None or not _same_layout(layout, problem):
            self._solver = None
            layout = _Layout(problem)
            matrix = layout.matrix(problem)
            cones = []
            if layout.eq.size:
                cones.append(clarabel.ZeroConeT(int(layout.eq.size)))
            if layout.upper.size + layout.lower.size:
                cones.append(clarabel.NonnegativeConeT(int(layout.upper.size + layout.lower.size)))
            solver = clarabel.DefaultSolver(
                layout.upper_pattern.csc(problem.P), problem.q, layout.dense_pattern.csc(matrix),
                layout.rhs(problem), cones, self._make_settings(),
            )
            self._solver, self._layout = solver, layout
        else:
            self._solver.update(
                P=layout.upper_pattern.values(problem.P), q=problem.q,
                A=layout.dense_pattern.values(layout.matrix(problem)), b=layout.rhs(problem),
            )
        built = perf_counter()
        solution = self._solver.solve()
        solved = perf_counter()
        status = _status_text(solution.status)
        x = np.array(solution.x, dtype=np.float64) if solution.x is not None else None
        z = np.array(solution.z, dtype=np.float64) if solution.z is not None else None
        duals = layout.duals(problem, z) if z is not None and z.shape == (layout.rows.size,) else None
        return BackendAnswer(
            x=x, status=status, duals=duals, build_time=built - start, solve_time=solved - built,
            iterations=int(solution.iterations),
        )


def _same_layout(layout: _Layout, problem: QPProblem) -> bool:
    st = problem.stacked
    if layout.key[0] != problem.n or layout.key[1] != st.lo.shape[0]:
        return False
    eq_start = st.n_box + st.n_ineq
    if layout.eq.size != st.n_eq or (layout.eq.size and layout.eq[0] != eq_start):
        return False
    # The finite-side pattern must match (one comparison per side).
    finite_up = np.isfinite(st.up[:eq_start])
    finite_lo = np.isfinite(st.lo[:eq_start])
    return bool(np.array_equal(np.flatnonzero(finite_up), layout.upper)
                and np.array_equal(np.flatnonzero(finite_lo), layout.lower))


def _status_text(status: Any) -> str:
    """'Solved' -> 'solved', 'PrimalInfeasible' -> 'primal infeasible'."""
    text = str(status).split(".")[-1]
    return "".join(" " + c.lower() if c.isupper() else c for c in text).strip()
