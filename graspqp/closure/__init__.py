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

from ..optim.lp import LPProblem
from ..optim.solution import LPResiduals
from ..optim.tolerance import MARGIN_TOL, RECHECK_TOL
from ..solvers.registry import closure_backends, default_closure_backend
from .contacts import CONTACT_MODELS, ContactModel, HardFinger, SoftFinger
from .force_closure import (
    force_closure,
    force_closure_batch,
    force_closure_from_wrench,
    force_closure_from_wrenches,
)
from .lp import RANK_RTOL, ClosureLP, build_closure_lp, wrench_rank
from .quality import ferrari_canny, ferrari_canny_batch, ferrari_canny_from_wrench, ferrari_canny_from_wrenches
from .results import ForceClosureBatch, ForceClosureResult, QualityBatch, QualityResult
from .settings import DEFAULT_CLOSURE, ClosureSettings, contact_model
from .wrench import primitive_wrench_matrix, primitive_wrench_matrix_batch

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
