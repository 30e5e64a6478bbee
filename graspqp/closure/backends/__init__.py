"""Registry of force-closure LP backends, by name.

============  ===============================================  ===================  ==========
name          solver                                           module               µs / LP
============  ===============================================  ===================  ==========
``daqp``      DAQP dual active set, ``daqp.solve`` LP mode      ``daqp_backend``     40–65
``clarabel``  Clarabel interior point, set up once per size     ``clarabel_backend`` 250–320
``highspy``   HiGHS primal simplex via highspy, reused object   ``highspy_backend``  320–400
``cvxpy``     cvxpy (DPP parameter W; its own LP solver)        ``cvxpy_backend``    2,500–3,000
``scipy``     HiGHS via ``scipy.optimize.linprog``              ``scipy_backend``    3,400–3,800
============  ===============================================  ===================  ==========

(solver-only medians for 2-contact soft and 3-contact hard LPs, 8 edges, on the 2-core
development machine; ``benchmarks/perf_closure.py`` measures them and the whole check.)
:data:`FALLBACK_ORDER` is also the preference order: fastest first. No backend had an
answer rejected by the re-check on the benchmark grasps, so the default is the fastest,
daqp. When a backend's answer fails the re-check, the next installed one in this order
is tried.
"""

from __future__ import annotations

from .base import ClosureBackend, LPAnswer
from .clarabel_backend import ClarabelBackend
from .cvxpy_backend import CvxpyBackend
from .daqp_backend import DaqpBackend
from .highspy_backend import HighspyBackend
from .scipy_backend import ScipyHighsBackend
from ...errors import SolverNotAvailable, UnknownNameError

__all__ = [
    "ClosureBackend",
    "LPAnswer",
    "FALLBACK_ORDER",
    "closure_backends",
    "default_closure_backend",
    "get_backend",
    "register_backend",
    "backend_order",
]

_REGISTRY: dict[str, type[ClosureBackend]] = {}
_INSTANCES: dict[str, ClosureBackend] = {}
_AVAILABLE: dict[str, bool] = {}  # find_spec costs ~50 µs: ask once per backend

FALLBACK_ORDER: list[str] = ["daqp", "clarabel", "highspy", "cvxpy", "scipy"]
"""Preference and fallback order (fastest first on the benchmark)."""


def register_backend(cls: type[ClosureBackend]) -> type[ClosureBackend]:
    """Add a backend class under ``cls.name`` (appended to the fallback order if new)."""
    _REGISTRY[cls.name] = cls
    if cls.name not in FALLBACK_ORDER:
        FALLBACK_ORDER.append(cls.name)
    _INSTANCES.pop(cls.name, None)
    _AVAILABLE.pop(cls.name, None)
    return cls


def _available(name: str) -> bool:
    if name not in _AVAILABLE:
        _AVAILABLE[name] = _REGISTRY[name].available()
    return _AVAILABLE[name]


for _cls in (DaqpBackend, ClarabelBackend, HighspyBackend, CvxpyBackend, ScipyHighsBackend):
    register_backend(_cls)


def closure_backends() -> tuple[str, ...]:
    """Names of the installed backends, in preference order."""
    return tuple(name for name in FALLBACK_ORDER if _available(name))


def default_closure_backend() -> str:
    """The first installed backend in preference order (the fastest that passes re-checks)."""
    installed = closure_backends()
    if not installed:
        raise SolverNotAvailable("any", f"none of {', '.join(FALLBACK_ORDER)} is installed")
    return installed[0]


def get_backend(name: str) -> ClosureBackend:
    """The (shared, lazily created) backend instance called ``name``.

    Raises:
        UnknownNameError: no backend of that name.
        SolverNotAvailable: its package is not installed.
    """
    if name not in _REGISTRY:
        raise UnknownNameError("closure backend", str(name), tuple(FALLBACK_ORDER))
    if name not in _INSTANCES:
        cls = _REGISTRY[name]
        if not _available(name):
            raise SolverNotAvailable(name, f"package {cls.package!r} is not installed")
        _INSTANCES[name] = cls()
    return _INSTANCES[name]


def backend_order(backend: str | None, fallback: bool = True) -> list[str]:
    """Backends to try: ``backend`` (default: :func:`default_closure_backend`) first, then,
    with ``fallback``, every other installed one in :data:`FALLBACK_ORDER`."""
    first = default_closure_backend() if backend is None else backend
    if first not in _REGISTRY:
        raise UnknownNameError("closure backend", str(first), tuple(FALLBACK_ORDER))
    if not fallback:
        return [first]
    return [first] + [name for name in closure_backends() if name != first]
