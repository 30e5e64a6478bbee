"""QP solver backends behind one interface, with re-checked answers and fallbacks.

Quick use::

    from graspqp.qp import QPProblem
    from graspqp.solvers import solve_qp, make_solver, available_solvers

    solution = solve_qp(QPProblem(P, q, G, h, lb=lb, ub=ub))     # default backend
    solver = make_solver("daqp")          # keep for a whole trajectory: workspaces reused
    for problem in steps:
        x = solver.solve(problem).x

Importing this package imports no solver: each backend imports its package on first use.
"""

from .base import Backend, BackendAnswer
from .registry import (
    DEFAULT_PREFERENCE,
    FALLBACK_ORDER,
    available_solvers,
    backend_names,
    default_solver,
    make_backend,
    register_backend,
)
from .solver import QPSolver, make_solver, solve_qp

__all__ = [
    "Backend",
    "BackendAnswer",
    "DEFAULT_PREFERENCE",
    "FALLBACK_ORDER",
    "QPSolver",
    "available_solvers",
    "backend_names",
    "default_solver",
    "make_backend",
    "make_solver",
    "register_backend",
    "solve_qp",
]
