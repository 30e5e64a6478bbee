"""The one registry of QP and LP backends: names, installed, defaults, errors that say what to install."""

from __future__ import annotations

import subprocess
import sys

import pytest

from graspqp.closure import force_closure
from graspqp.errors import InvalidInputError, SolverNotAvailable, UnknownNameError
from graspqp.solvers import (
    LP_FALLBACK_ORDER,
    QPSolver,
    available_solvers,
    backend_names,
    closure_backends,
    default_closure_backend,
    default_solver,
    make_backend,
    make_solver,
    register_backend,
    solve_qp,
    unregister_backend,
)

from ..closure.grasps import equator
from .problems import NoPointBackend, feasible_problem

BACKENDS = available_solvers()
LP_BACKENDS = closure_backends()


def test_default_solver_is_installed_and_solves():
    name = default_solver()
    assert name in BACKENDS
    if "daqp" in BACKENDS:
        assert name == "daqp"
    solution = solve_qp(feasible_problem())
    assert solution.backend == name and not solution.fell_back
    assert solution.build_time >= 0 and solution.solve_time > 0 and solution.total_time >= solution.solve_time


def test_unknown_and_uninstalled_names_and_bad_problems():
    with pytest.raises(UnknownNameError) as raised:
        make_solver("gurobi")
    assert "daqp" in str(raised.value)
    with pytest.raises(UnknownNameError):
        solve_qp(feasible_problem(), "nosuch")
    register_backend("fake:missing", NoPointBackend, installed=lambda: False)
    try:
        assert "fake:missing" not in available_solvers()
        with pytest.raises(SolverNotAvailable):
            make_backend("fake:missing")
        # In a chain, an uninstalled backend is a rejected attempt, not an error.
        solution = QPSolver(["fake:missing", "daqp"]).solve(feasible_problem())
        assert solution.attempts[0].status == "not available"
    finally:
        unregister_backend("fake:missing")
    with pytest.raises(InvalidInputError):
        QPSolver(["daqp"]).solve("not a problem")
    with pytest.raises(InvalidInputError):
        QPSolver([])


def test_importing_the_package_loads_no_solver():
    code = (
        "import sys, graspqp.solvers, graspqp.optim; "
        "heavy = [m for m in ('cvxpy', 'qpsolvers', 'daqp', 'osqp', 'clarabel', 'proxsuite', 'piqp', 'highspy') "
        "if m in sys.modules]; print(heavy); sys.exit(1 if heavy else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr


def test_runtime_dependency_backends_are_listed():
    assert {"daqp", "clarabel", "highspy", "scipy"} <= set(LP_BACKENDS)


def test_one_registry_holds_both_kinds_under_their_own_names():
    # "daqp" solves the step QP and the closure LP: two backends, one name, two kinds.
    assert "daqp" in backend_names("qp") and "daqp" in backend_names("lp")
    assert type(make_backend("daqp", "qp")) is not type(make_backend("daqp", "lp"))
    assert closure_backends()[0] == default_closure_backend()
    assert list(closure_backends()) == [name for name in LP_FALLBACK_ORDER if name in closure_backends()]
    with pytest.raises(UnknownNameError, match="closure backend"):
        make_backend("quadprog", "lp")
    with pytest.raises(UnknownNameError, match="problem kind"):
        backend_names("milp")


def test_a_missing_backend_names_what_to_install():
    register_backend("fake:cvx", NoPointBackend, installed=lambda: False, install="graspqp[cvxpy]")
    try:
        with pytest.raises(SolverNotAvailable, match=r"pip install graspqp\[cvxpy\]") as raised:
            make_backend("fake:cvx")
        assert raised.value.install == "graspqp[cvxpy]"
    finally:
        unregister_backend("fake:cvx")
    assert "fake:cvx" not in backend_names()


def test_default_backend_is_installed_and_first():
    assert default_closure_backend() == LP_BACKENDS[0]
    assert force_closure(equator(3), equator(3)).solver == default_closure_backend()
