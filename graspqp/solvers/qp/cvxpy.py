"""cvxpy as a backend: a DPP-parametrised problem built once per shape, re-solved.

``"cvxpy:clarabel"`` and ``"cvxpy:osqp"``. The problem

    minimise ½‖L x‖² + qᵀx   s.t.  G_f x ≤ h_f,  A x = b,  x_j ≥ lb_j,  x_j ≤ ub_j

is written with cvxpy Parameters (L with LᵀL = P, q, G, h, A, b, bounds) so that it is
DPP: cvxpy canonicalises it once per structure and each later step only writes the
parameter values (G_f, h_f: the rows of G with a finite h; only finite bounds are kept,
so the structure key includes those patterns). L is the transposed Cholesky factor of P,
or √λ·Vᵀ from an eigen-decomposition when P is only semidefinite.

With ``rebuild=True`` the problem is instead built from constants on every call — the
naive way, kept only as a baseline for the benchmarks.

OSQP is called with ``warm_start=False``: with cvxpy's default warm start it returned
stale "optimal" points, measured here, when the problem drifts from step to step (cvxpy's
cached path updates only the nonzero values, so a moved sparsity pattern with the same
count goes unnoticed), with eps 1e-9, and with polishing off (osqp/osqp#785: it prints on
every solve with no active constraint).
cvxpy is imported on first use (~1.3 s).
"""

from __future__ import annotations

import warnings
from time import perf_counter
from typing import Any

import numpy as np

from ...optim.qp import QPProblem
from ...optim.solution import QPDuals
from ..base import Backend, BackendAnswer, modules_installed

__all__ = ["CvxpyQPBackend", "CVXPY_OPTIONS"]

CVXPY_OPTIONS: dict[str, dict[str, Any]] = {
    "CLARABEL": {"tol_gap_abs": 1e-18, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
    "OSQP": {"warm_start": False, "eps_abs": 1e-9, "eps_rel": 1e-9, "max_iter": 20000, "polishing": False},
}

_MODULES = {"CLARABEL": "clarabel", "OSQP": "osqp"}


def _factor(P: np.ndarray) -> np.ndarray:
    """L with LᵀL = P."""
    try:
        return np.linalg.cholesky(P).T
    except np.linalg.LinAlgError:
        eigenvalues, vectors = np.linalg.eigh(P)
        return np.sqrt(np.maximum(eigenvalues, 0.0))[:, None] * vectors.T


class _Parametrised:
    """The DPP problem for one structure, with its parameters and constraints."""

    def __init__(self, problem: QPProblem, finite_h: np.ndarray, finite_lb: np.ndarray, finite_ub: np.ndarray,
                 constant: bool) -> None:
        import cvxpy as cp

        n = problem.n
        self.finite_h, self.finite_lb, self.finite_ub = finite_h, finite_lb, finite_ub
        x = cp.Variable(n)
        self.x = x

        def data(value: np.ndarray, shape: tuple[int, ...]) -> Any:
            return value if constant else cp.Parameter(shape)

        self.params: dict[str, Any] = {}
        if constant:
            objective = 0.5 * cp.quad_form(x, cp.psd_wrap(problem.P)) + problem.q @ x
        else:
            self.params["L"] = cp.Parameter((n, n))
            self.params["q"] = cp.Parameter(n)
            objective = 0.5 * cp.sum_squares(self.params["L"] @ x) + self.params["q"] @ x
        self.ineq = self.eq = self.lower = self.upper = None
        constraints = []
        if finite_h.size:
            G = problem.G[finite_h] if constant else self._param("G", (finite_h.size, n))
            h = problem.h[finite_h] if constant else self._param("h", (finite_h.size,))
            self.ineq = G @ x <= h
            constraints.append(self.ineq)
        if problem.n_eq:
            A = problem.A if constant else self._param("A", (problem.n_eq, n))
            b = problem.b if constant else self._param("b", (problem.n_eq,))
            self.eq = A @ x == b
            constraints.append(self.eq)
        if finite_lb.size:
            lb = problem.lb[finite_lb] if constant else self._param("lb", (finite_lb.size,))
            self.lower = x[finite_lb] >= lb
            constraints.append(self.lower)
        if finite_ub.size:
            ub = problem.ub[finite_ub] if constant else self._param("ub", (finite_ub.size,))
            self.upper = x[finite_ub] <= ub
            constraints.append(self.upper)
        self.problem = cp.Problem(cp.Minimize(objective), constraints)

    def _param(self, name: str, shape: tuple[int, ...]) -> Any:
        import cvxpy as cp

        self.params[name] = cp.Parameter(shape)
        return self.params[name]

    def assign(self, problem: QPProblem) -> None:
        p = self.params
        p["L"].value = _factor(problem.P)
        p["q"].value = problem.q
        if "G" in p:
            p["G"].value = problem.G[self.finite_h]
            p["h"].value = problem.h[self.finite_h]
        if "A" in p:
            p["A"].value = problem.A
            p["b"].value = problem.b
        if "lb" in p:
            p["lb"].value = problem.lb[self.finite_lb]
        if "ub" in p:
            p["ub"].value = problem.ub[self.finite_ub]

    def duals(self, problem: QPProblem) -> QPDuals | None:
        ineq = eq = box = None
        try:
            if problem.n_ineq:
                ineq = np.zeros(problem.n_ineq)
                if self.ineq is not None:
                    ineq[self.finite_h] = self.ineq.dual_value
            if problem.n_eq:
                eq = np.asarray(self.eq.dual_value, dtype=np.float64)
            if problem.stacked.n_box:
                box = np.zeros(problem.n)
                if self.upper is not None:
                    box[self.finite_ub] += self.upper.dual_value
                if self.lower is not None:
                    box[self.finite_lb] -= self.lower.dual_value
        except (TypeError, ValueError):  # no dual values (solver failed)
            return None
        return QPDuals.from_parts(problem, ineq=ineq, eq=eq, box=box)


class CvxpyQPBackend(Backend):
    """cvxpy with CLARABEL or OSQP; DPP re-solve (or rebuild every call, for baselines)."""

    requires = ("cvxpy",)
    install = "graspqp[cvxpy]"

    def __init__(self, solver: str = "CLARABEL", *, rebuild: bool = False, **options: Any) -> None:
        solver = solver.upper()
        if solver not in _MODULES:
            raise ValueError(f"cvxpy backend supports {sorted(_MODULES)}, not {solver!r}")
        self.solver = solver
        self.rebuild = rebuild
        self.name = f"cvxpy{'-rebuild' if rebuild else ''}:{solver.lower()}"
        self.options = {**CVXPY_OPTIONS[solver], **options}
        self._cache: dict[tuple[Any, ...], _Parametrised] = {}

    @classmethod
    def installed_for(cls, solver: str) -> bool:
        """True if cvxpy and the solver's package are installed."""
        module = _MODULES.get(solver.upper())
        return module is not None and modules_installed("cvxpy", module)

    @classmethod
    def install_for(cls, solver: str) -> str:
        """What to ``pip install`` for cvxpy with this solver."""
        return f"{cls.install} {_MODULES.get(solver.upper(), solver.lower())}"

    def reset(self) -> None:
        self._cache.clear()

    def solve(self, problem: QPProblem) -> BackendAnswer:
        start = perf_counter()
        finite_h = np.flatnonzero(np.isfinite(problem.h)) if problem.n_ineq else np.empty(0, dtype=np.intp)
        finite_lb = np.flatnonzero(np.isfinite(problem.lb)) if problem.lb is not None else np.empty(0, dtype=np.intp)
        finite_ub = np.flatnonzero(np.isfinite(problem.ub)) if problem.ub is not None else np.empty(0, dtype=np.intp)
        if self.rebuild:
            model = _Parametrised(problem, finite_h, finite_lb, finite_ub, constant=True)
        else:
            key = (problem.n, problem.n_ineq, problem.n_eq, finite_h.tobytes(), finite_lb.tobytes(),
                   finite_ub.tobytes())
            model = self._cache.get(key)
            if model is None:
                model = _Parametrised(problem, finite_h, finite_lb, finite_ub, constant=False)
                if len(self._cache) > 32:  # a trajectory has a handful of shapes
                    self._cache.clear()
                self._cache[key] = model
            model.assign(problem)
        built = perf_counter()
        import cvxpy as cp

        try:
            with warnings.catch_warnings():
                # "Solution may be inaccurate": the status says so and graspqp re-checks x.
                warnings.simplefilter("ignore", UserWarning)
                model.problem.solve(solver=getattr(cp, self.solver), **self.options)
        except cp.error.SolverError as error:
            solved = perf_counter()
            return BackendAnswer(x=None, status=f"solver error: {error}", build_time=built - start,
                                 solve_time=solved - built)
        solved = perf_counter()
        value = model.x.value
        x = None if value is None else np.array(value, dtype=np.float64).reshape(-1)
        duals = model.duals(problem) if x is not None else None
        return BackendAnswer(x=x, status=str(model.problem.status), duals=duals, build_time=built - start,
                             solve_time=solved - built)
