"""Force closure and grasp quality: friction cones, primitive wrenches, the LP test, ε.

    from graspqp.closure import ClosureSettings, force_closure, ferrari_canny
    r = force_closure(points, normals)                      # soft contacts, μ = 0.5, 8 edges
    r = force_closure(points, normals, ClosureSettings(mu=0.3, contact="hard"))
    r = force_closure(points, normals, contact="hard")      # an override of the defaults
    r.is_force_closure, r.margin, r.rank
    q = ferrari_canny(points, normals)
    q.epsilon, q.status

Modules: ``settings`` (:class:`ClosureSettings`, the one friction-model bundle and its
default), ``contacts`` (hard/soft finger models, cone edges), ``wrench`` (W), ``lp`` (the
rank test, the LP of W), ``force_closure``, ``quality`` (ε), ``results``. The LP as
arrays and its re-check are :mod:`graspqp.optim`; its solvers :mod:`graspqp.solvers`.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

# Loaded on first use: ``ClosureSettings`` (the command line's defaults) must not pull in
# the LP, qhull and the solver registry.
_LAZY = {
    "CONTACT_MODELS": ".contacts",
    "ClosureLP": ".lp",
    "ClosureSettings": ".settings",
    "ContactModel": ".contacts",
    "DEFAULT_CLOSURE": ".settings",
    "ForceClosureBatch": ".results",
    "ForceClosureResult": ".results",
    "HardFinger": ".contacts",
    "LPProblem": "..optim.lp",
    "LPResiduals": "..optim.solution",
    "MARGIN_TOL": "..optim.tolerance",
    "QualityBatch": ".results",
    "QualityResult": ".results",
    "RANK_RTOL": ".lp",
    "RECHECK_TOL": "..optim.tolerance",
    "SoftFinger": ".contacts",
    "build_closure_lp": ".lp",
    "closure_backends": "..solvers.registry",
    "contact_model": ".settings",
    "default_closure_backend": "..solvers.registry",
    "ferrari_canny": ".quality",
    "ferrari_canny_batch": ".quality",
    "ferrari_canny_from_wrench": ".quality",
    "ferrari_canny_from_wrenches": ".quality",
    "force_closure": ".force_closure",
    "force_closure_batch": ".force_closure",
    "force_closure_from_wrench": ".force_closure",
    "force_closure_from_wrenches": ".force_closure",
    "primitive_wrench_matrix": ".wrench",
    "primitive_wrench_matrix_batch": ".wrench",
    "wrench_rank": ".lp",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'graspqp.closure' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


class _LazyPackage(types.ModuleType):
    """Keeps ``force_closure`` the function: importing the submodule of that name (as
    ``quality`` does) would otherwise bind the module over it, and ``graspqp.force_closure``
    would then be a module, depending on what was used first."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _LAZY and isinstance(value, types.ModuleType):
            return  # the import system binding a submodule: sys.modules still has it
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _LazyPackage


__all__ = [
    "CONTACT_MODELS",
    "DEFAULT_CLOSURE",
    "MARGIN_TOL",
    "RANK_RTOL",
    "RECHECK_TOL",
    "ClosureLP",
    "ClosureSettings",
    "ContactModel",
    "ForceClosureBatch",
    "ForceClosureResult",
    "HardFinger",
    "LPProblem",
    "LPResiduals",
    "QualityBatch",
    "QualityResult",
    "SoftFinger",
    "build_closure_lp",
    "closure_backends",
    "contact_model",
    "default_closure_backend",
    "ferrari_canny",
    "ferrari_canny_batch",
    "ferrari_canny_from_wrench",
    "ferrari_canny_from_wrenches",
    "force_closure",
    "force_closure_batch",
    "force_closure_from_wrench",
    "force_closure_from_wrenches",
    "primitive_wrench_matrix",
    "primitive_wrench_matrix_batch",
    "wrench_rank",
]
