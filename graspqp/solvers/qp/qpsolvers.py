"""Any qpsolvers solver as a backend: ``"qpsolvers:<solver>"``.

Each call builds a :class:`qpsolvers.Problem` and calls :func:`qpsolvers.solve_problem`;
nothing is kept between calls, so this is the slow, general path (and the reference for
"what a plain qpsolvers call costs"). qpsolvers itself is imported on first use: it
imports every installed backend when it loads (~0.5 s here).

Per-solver options, each chosen against a wrong answer that looked like success when
measured here (the re-check caught it; these settings avoid it):

* osqp: eps_abs = eps_rel = 1e-9 (its 1e-3 default is off by up to 1e-2); polishing off
  (OSQP 1.x prints on every solve without an active set, osqp/osqp#785).
* proxqp: ``check_duality_gap=True`` (off by default, so it could stop at a point with a
  large duality gap), eps_abs 1e-9 on the residuals and the gap, dense backend.
* clarabel, piqp: duality gap 1e-18 absolute and 1e-12 relative, residuals 1e-12/1e-13.
  Step objectives are tiny (squared displacements in metres, ~1e-7 on the recorded
  towel-roll steps): gaps of 1e-9..1e-10 — already tighter than their defaults — left
  answers ~1e-4 suboptimal relative to the objective, which the re-check rejected on up
  to half of the benchmark problems.
* daqp: primal_tol 1e-9 (default 1e-6 leaves inactive rows violated by up to 1e-6).
* highs: at most 1000 QP iterations and 0.5 s — HiGHS 1.16's QP solver cycled without
  end on a 3-variable problem of the tests. qpsolvers >= 4.13 is required: 4.11 passed
  highspy the full P and got wrong answers.
* quadprog: defaults (Goldfarb–Idnani, solves the KKT system of its active set exactly).

Sparse solvers (osqp, clarabel, highs) get CSC matrices, converted here in the build step
rather than by qpsolvers with a warning per call.
"""

from __future__ import annotations

import warnings
from time import perf_counter
from typing import Any

import numpy as np

from ...optim.qp import QPProblem
from ...optim.solution import QPDuals
from ..base import Backend, BackendAnswer, modules_installed

__all__ = ["QpsolversQPBackend", "QPSOLVERS_OPTIONS", "QPSOLVERS_MODULES"]

#: The module each qpsolvers solver needs (what qpsolvers itself tries to import; each is
#: also the name of the pip package that provides it).
QPSOLVERS_MODULES: dict[str, str] = {
    "daqp": "daqp",
    "osqp": "osqp",
    "clarabel": "clarabel",
    "proxqp": "proxsuite",
    "piqp": "piqp",
    "highs": "highspy",
    "quadprog": "quadprog",
}

QPSOLVERS_OPTIONS: dict[str, dict[str, Any]] = {
    "daqp": {"primal_tol": 1e-9},
    "osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": False, "max_iter": 20000},
    "clarabel": {"tol_gap_abs": 1e-18, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
    "proxqp": {
        "backend": "dense",
        "eps_abs": 1e-9,
        "eps_rel": 0.0,
        "check_duality_gap": True,
        "eps_duality_gap_abs": 1e-9,
        "eps_duality_gap_rel": 0.0,
    },
    "piqp": {"eps_abs": 1e-13, "eps_rel": 1e-12, "eps_duality_gap_abs": 1e-18, "eps_duality_gap_rel": 1e-12},
    # HiGHS 1.16's QP active-set method cycled forever on a 3-variable test problem:
    # cap its iterations (these problems need tens) and its time, and let the re-check judge.
    "highs": {"qp_iteration_limit": 1000, "time_limit": 0.5},
    "quadprog": {},
}

_SPARSE = {"osqp", "clarabel", "highs"}


class QpsolversQPBackend(Backend):
    """One qpsolvers solver, called through :func:`qpsolvers.solve_problem` each time."""

    requires = ("qpsolvers",)

    def __init__(self, solver: str, **options: Any) -> None:
        self.solver = solver
        self.name = f"qpsolvers:{solver}"
        self.options = {**QPSOLVERS_OPTIONS.get(solver, {}), **options}

    @classmethod
    def installed_for(cls, solver: str) -> bool:
        """True if qpsolvers and this solver's package are installed."""
        module = QPSOLVERS_MODULES.get(solver)
        return module is not None and modules_installed("qpsolvers", module)

    @classmethod
    def install_for(cls, solver: str) -> str:
        """What to ``pip install`` for this solver through qpsolvers."""
        return f"qpsolvers {QPSOLVERS_MODULES.get(solver, solver)}"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        import qpsolvers

        start = perf_counter()
        P, G, A = problem.P, problem.G, problem.A
        if self.solver in _SPARSE:
            from scipy import sparse

            P = sparse.csc_matrix(P)
            G = None if G is None else sparse.csc_matrix(G)
            A = None if A is None else sparse.csc_matrix(A)
        qp = qpsolvers.Problem(P, problem.q, G, problem.h, A, problem.b, problem.lb, problem.ub)
        built = perf_counter()
        with warnings.catch_warnings():
            # qpsolvers warns about conversions it makes and about OSQP's raise_error
            # default; the answer is re-checked, so these carry no information here.
            warnings.simplefilter("ignore")
            solution = qpsolvers.solve_problem(qp, solver=self.solver, **self.options)
        solved = perf_counter()
        x = None if solution.x is None else np.array(solution.x, dtype=np.float64).reshape(-1)
        duals = QPDuals.from_parts(problem, ineq=solution.z, eq=solution.y, box=solution.z_box)
        status = "solved" if solution.found else "not found"
        return BackendAnswer(x=x, status=status, duals=duals, build_time=built - start, solve_time=solved - built)
