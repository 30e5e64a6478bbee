"""One controller step as a QP: follow the law's displacement as closely as the hand's limits allow.

    minimise ½ ‖J Δq − Δx*‖² + ½ λ Δqᵀ diag(M) Δq + ½ ν ‖Nᵀ Δq‖²
    s.t.     lower ≤ Δq ≤ upper,  G Δq ≤ h

* :mod:`~graspqp.step.build`: :func:`build_step` — the QP as plain, inspectable arrays
  (:class:`~graspqp.optim.QPProblem`) and the :class:`StepMetadata` to read it back;
* :mod:`~graspqp.step.relax`: the two-phase relaxation of rows violated at the start;
* :mod:`~graspqp.step.solve`: :func:`solve_step` (any backend chain, re-checked) →
  :class:`StepOutcome` with the binding limits' labels, and :func:`take_step`, one whole
  step of one grasp;
* :mod:`~graspqp.step.settings`: :class:`StepSettings`, the QP's weights.

The refinement loop (:mod:`graspqp.refinement`) runs these steps; this package never imports it.
"""

from .build import MET_TOLERANCE, StepMetadata, build_step, build_step_unchecked, check_limits
from .relax import build_relaxation, relaxed_step
from .settings import StepSettings
from .solve import StepOutcome, binding_labels, solve_step, take_step

__all__ = [
    "MET_TOLERANCE",
    "StepMetadata",
    "StepOutcome",
    "StepSettings",
    "binding_labels",
    "build_relaxation",
    "build_step",
    "build_step_unchecked",
    "check_limits",
    "relaxed_step",
    "solve_step",
    "take_step",
]
