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

from .settings import DEFAULT_CLOSURE, ClosureSettings, contact_model

# The rest loads on first use: `import graspqp` imports ClosureSettings (the refinement
# loop's default), and should not pay for the LP, the wrench matrices and the result types.
_LAZY = {
    "LPProblem": "..optim.lp",
    "LPResiduals": "..optim.solution",
    "MARGIN_TOL": "..optim.tolerance",
    "RECHECK_TOL": "..optim.tolerance",
    "closure_backends": "..solvers.registry",
    "default_closure_backend": "..solvers.registry",
    **{name: ".contacts" for name in ("CONTACT_MODELS", "ContactModel", "HardFinger", "SoftFinger")},
    **{name: ".force_closure" for name in (
        "force_closure", "force_closure_batch", "force_closure_from_wrench", "force_closure_from_wrenches")},
    **{name: ".lp" for name in ("RANK_RTOL", "ClosureLP", "build_closure_lp", "wrench_rank")},
    **{name: ".quality" for name in (
        "ferrari_canny", "ferrari_canny_batch", "ferrari_canny_from_wrench", "ferrari_canny_from_wrenches")},
    **{name: ".results" for name in ("ForceClosureBatch", "ForceClosureResult", "QualityBatch", "QualityResult")},
    **{name: ".wrench" for name in ("primitive_wrench_matrix", "primitive_wrench_matrix_batch")},
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'graspqp.closure' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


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
