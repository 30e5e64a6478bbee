"""Force closure and grasp quality: friction cones, primitive wrenches, the LP test, ε.

    from graspqp.closure import force_closure, ferrari_canny
    r = force_closure(points, normals, mu=0.5, contact="soft", edges=8)   # normals outward
    r.is_force_closure, r.margin, r.rank
    q = ferrari_canny(points, normals, mu=0.5, contact="soft", edges=8)
    q.epsilon, q.status

Modules: ``contacts`` (hard/soft finger models, cone edges), ``wrench`` (W), ``lp``
(the LP as arrays, rank test), ``backends`` (LP solvers by name), ``recheck`` (graspqp's
own check of every LP answer), ``force_closure``, ``quality`` (ε), ``results``.
"""

from .backends import closure_backends, default_closure_backend
from .contacts import CONTACT_MODELS, ContactModel, HardFinger, SoftFinger, contact_model
from .force_closure import (
    MARGIN_TOL,
    force_closure,
    force_closure_batch,
    force_closure_from_wrench,
    force_closure_from_wrenches,
)
from .lp import RANK_RTOL, ClosureLP, build_closure_lp, wrench_rank
from .quality import ferrari_canny, ferrari_canny_batch, ferrari_canny_from_wrench, ferrari_canny_from_wrenches
from .recheck import RECHECK_TOL, LPResiduals
from .results import ForceClosureBatch, ForceClosureResult, QualityBatch, QualityResult
from .wrench import primitive_wrench_matrix, primitive_wrench_matrix_batch

__all__ = [
    "CONTACT_MODELS",
    "MARGIN_TOL",
    "RANK_RTOL",
    "RECHECK_TOL",
    "ClosureLP",
    "ContactModel",
    "ForceClosureBatch",
    "ForceClosureResult",
    "HardFinger",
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
