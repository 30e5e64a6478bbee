"""Solver backends for the step QP and the force-closure LP: one tree, one registry, one chain.

Quick use::

    from graspqp.optim import QPProblem
    from graspqp.solvers import solve_qp, make_solver, available_solvers

    solution = solve_qp(QPProblem(P, q, G, h, lb=lb, ub=ub))     # default backend
    solver = make_solver("daqp")          # keep for a whole trajectory: workspaces reused
    for problem in steps:
        x = solver.solve(problem).x

Layout: :mod:`.base` (the :class:`Backend` base and its :class:`BackendAnswer`, both
kinds), :mod:`.registry` (names, installed, defaults, fallback orders per kind),
:mod:`.chain` (try, re-check, fall back, :class:`~graspqp.errors.NoSolutionFound`),
:mod:`.qp` and :mod:`.lp` (one module per solver). Importing this package imports no
solver: each backend imports its package on first use.
"""

from .base import PROBLEM_KINDS, Backend, BackendAnswer
from .chain import BatchResult, LPSolver, QPSolver, SolverChain, make_solver, solve_qp
from .registry import (
    DEFAULT_PREFERENCE,
    FALLBACK_ORDER,
    FALLBACK_ORDERS,
    LP_FALLBACK_ORDER,
    PREFERENCE,
    available_backends,
    available_solvers,
    backend_names,
    backend_order,
    closure_backends,
    default_backend,
    default_closure_backend,
    default_solver,
    get_backend,
    is_installed,
    make_backend,
    register_backend,
    unregister_backend,
)

__all__ = [
    "Backend",
    "BackendAnswer",
    "BatchResult",
    "DEFAULT_PREFERENCE",
    "FALLBACK_ORDER",
    "FALLBACK_ORDERS",
    "LPSolver",
    "LP_FALLBACK_ORDER",
    "PREFERENCE",
    "PROBLEM_KINDS",
    "QPSolver",
    "SolverChain",
    "available_backends",
    "available_solvers",
    "backend_names",
    "backend_order",
    "closure_backends",
    "default_backend",
    "default_closure_backend",
    "default_solver",
    "get_backend",
    "is_installed",
    "make_backend",
    "make_solver",
    "register_backend",
    "solve_qp",
    "unregister_backend",
]
