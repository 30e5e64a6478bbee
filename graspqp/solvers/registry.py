"""The registry of QP backends: names, which are installed, the default, the fallback order.

Names:

* ``"daqp"``, ``"osqp"``, ``"clarabel"`` — native APIs, set up once per problem structure
  and updated in place each step (:mod:`.daqp_native`, :mod:`.osqp_native`,
  :mod:`.clarabel_native`).
* ``"qpsolvers:<solver>"`` for each installed qpsolvers solver among daqp, osqp, clarabel,
  proxqp, piqp, highs, quadprog (:mod:`.qpsolvers_backend`).
* ``"cvxpy:clarabel"``, ``"cvxpy:osqp"`` — a DPP-parametrised cvxpy problem built once
  per structure (:mod:`.cvxpy_backend`).

Whether a backend is installed is decided with ``importlib.util.find_spec`` — without
importing anything — so ``import graspqp.solvers`` never loads cvxpy or qpsolvers.

:data:`DEFAULT_PREFERENCE` orders the backends by the median build+solve time measured in
``benchmarks/perf_solvers.py`` among those that passed every re-check there;
:func:`default_solver` is the first installed one. :data:`FALLBACK_ORDER` is the chain tried
after the requested backend fails: the three native solvers, each a different algorithm
(dual active set, interior point, ADMM), then two qpsolvers backends of two more families
(piqp: proximal interior point; quadprog: Goldfarb–Idnani dual active set). cvxpy is not in
it: it calls the same solvers again, 100x slower, after a 1.3 s import. The first time the
chain reaches a qpsolvers backend, qpsolvers is imported (~0.5 s), once per process.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import SolverNotAvailable, UnknownNameError
from .base import Backend
from .clarabel_native import ClarabelBackend
from .cvxpy_backend import CvxpyBackend
from .daqp_native import DaqpBackend
from .osqp_native import OsqpBackend
from .qpsolvers_backend import QPSOLVERS_MODULES, QpsolversBackend

__all__ = [
    "BackendSpec",
    "DEFAULT_PREFERENCE",
    "FALLBACK_ORDER",
    "available_solvers",
    "backend_names",
    "default_solver",
    "make_backend",
    "register_backend",
]


@dataclass(frozen=True)
class BackendSpec:
    """How to make one named backend, and how to tell whether it can be made here."""

    name: str
    factory: Callable[[], Backend]
    installed: Callable[[], bool]
    description: str = ""


_REGISTRY: dict[str, BackendSpec] = {}


def register_backend(
    name: str,
    factory: Callable[[], Backend],
    installed: Callable[[], bool] = lambda: True,
    description: str = "",
    *,
    replace: bool = False,
) -> None:
    """Add a backend under ``name`` (``replace=True`` to overwrite an existing one)."""
    if name in _REGISTRY and not replace:
        raise ValueError(f"a backend named {name!r} is already registered (pass replace=True)")
    _REGISTRY[name] = BackendSpec(name, factory, installed, description)


def _register_builtin() -> None:
    register_backend("daqp", DaqpBackend, DaqpBackend.installed, "daqp native, dual active set, workspace reused")
    register_backend("osqp", OsqpBackend, OsqpBackend.installed, "OSQP native (ADMM), eps 1e-9, updated in place")
    register_backend("clarabel", ClarabelBackend, ClarabelBackend.installed,
                     "Clarabel native (interior point), updated in place")
    for solver in QPSOLVERS_MODULES:
        register_backend(
            f"qpsolvers:{solver}",
            lambda solver=solver: QpsolversBackend(solver),
            lambda solver=solver: QpsolversBackend.installed_for(solver),
            f"qpsolvers.solve_problem(solver={solver!r}), rebuilt each call",
        )
    for solver in ("CLARABEL", "OSQP"):
        register_backend(
            f"cvxpy:{solver.lower()}",
            lambda solver=solver: CvxpyBackend(solver),
            lambda solver=solver: CvxpyBackend.installed_for(solver),
            f"cvxpy DPP problem built once per structure, solved by {solver}",
        )


_register_builtin()

#: Fastest first by median build+solve in benchmarks/results/perf_solvers.md (n = 6-9,
#: 12-21 two-sided rows; every one passed all 240 re-checks there): daqp 8-14 µs,
#: qpsolvers:daqp 27-46, quadprog 42-74, piqp 59-159, proxqp 89-257, osqp 105-225,
#: clarabel 114-373 (a shared 2-core machine; see the file for the run's conditions).
DEFAULT_PREFERENCE: tuple[str, ...] = (
    "daqp",
    "qpsolvers:daqp",
    "qpsolvers:quadprog",
    "qpsolvers:piqp",
    "qpsolvers:proxqp",
    "osqp",
    "clarabel",
)

#: Tried, in this order, after the requested backend is rejected (see the module docstring).
FALLBACK_ORDER: tuple[str, ...] = ("daqp", "clarabel", "osqp", "qpsolvers:piqp", "qpsolvers:quadprog")


def backend_names() -> tuple[str, ...]:
    """Every registered backend name, installed or not."""
    return tuple(_REGISTRY)


def available_solvers() -> tuple[str, ...]:
    """The registered backends whose packages are installed, in registry order."""
    return tuple(name for name, spec in _REGISTRY.items() if spec.installed())


def default_solver() -> str:
    """The first installed backend of :data:`DEFAULT_PREFERENCE` (normally ``"daqp"``)."""
    installed = available_solvers()
    for name in DEFAULT_PREFERENCE:
        if name in installed:
            return name
    if installed:
        return installed[0]
    raise SolverNotAvailable("default", "no QP solver backend is installed (install daqp: pip install daqp)")


def spec(name: str) -> BackendSpec:
    """The registry entry for ``name`` (UnknownNameError if there is none)."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownNameError("solver backend", name, backend_names()) from None


def make_backend(name: str) -> Backend:
    """A new instance of the backend ``name``.

    Raises:
        UnknownNameError: no backend has that name.
        SolverNotAvailable: its package is not installed.
    """
    entry = spec(name)
    if not entry.installed():
        raise SolverNotAvailable(name, "its package is not installed")
    backend = entry.factory()
    backend.name = name
    return backend
