"""The refinement loop: follow a control law until unit frictionless equilibrium, then judge the grasp.

* :mod:`~graspqp.refinement.api`: :func:`refine` / :func:`refine_batch`, the one entry point
  (free contacts, or a hand under limits with every step a QP); closure judged unless ``closure=None``;
* :mod:`~graspqp.refinement.loop`: :func:`run_refinement`, the :class:`Stepper` seam,
  :class:`LoopSettings` (h, max_move, tol, max_steps);
* :mod:`~graspqp.refinement.free` / :mod:`~graspqp.refinement.hand`: the free-contact and
  step-QP steppers;
* :mod:`~graspqp.refinement.result`: :class:`RefineResult` and the typed per-step
  :class:`StepRecords`;
* :mod:`~graspqp.refinement.starts`: initial grasps (free contacts, gripper, the paper's
  towel-roll and bottle protocols);
* :mod:`~graspqp.refinement.closure`: :class:`ClosureSettings` and the batched verdicts;
* :mod:`~graspqp.refinement.antipodal_pairs`: reachable antipodal pairs of a two-finger hand on
  a table (:func:`reachable_equilibrium`, the feasibility search);
* :mod:`~graspqp.refinement.hand_escapes`: :func:`refine_hand_with_restarts`, a held or
  stalled hand re-placed within the trial's budget (a two-contact hand at a reachable antipodal
  pair, a three-contact hand at a new settled start);
* :mod:`~graspqp.refinement.equilibrium_census`: :func:`equilibrium_census`, the free contacts'
  equilibria of an object classified by what a two-finger hand on a table can hold.
"""

from .antipodal_pairs import antipodal_pairs, reachable_equilibrium
from .api import refine, refine_batch
from .closure import ClosureSettings, evaluate_closure, grasp_closure
from .equilibrium_census import equilibrium_census
from .deprecated import refine_hand, refine_hand_batch
from .free import FreeContactStepper, initial_points
from .hand import CONTACT_TOLERANCE, QPStepper
from .hand_escapes import refine_hand_with_restarts
from .loop import (
    DEFAULT_MAX_MOVE,
    DEFAULT_MAX_STEPS,
    DEFAULT_STEP,
    DEFAULT_TOL,
    MAX_INITIAL_OFFSET,
    LoopSettings,
    Stepper,
    check_near_surface,
    run_refinement,
)
from .result import RefineResult, StepRecords
from .model_starts import hand_starts, settled_starts
from .starts import bottle_starts, clear_gripper_starts, free_contact_starts, gripper_starts, towel_roll_starts

__all__ = [
    "CONTACT_TOLERANCE",
    "DEFAULT_MAX_MOVE",
    "DEFAULT_MAX_STEPS",
    "DEFAULT_STEP",
    "DEFAULT_TOL",
    "MAX_INITIAL_OFFSET",
    "ClosureSettings",
    "FreeContactStepper",
    "LoopSettings",
    "QPStepper",
    "RefineResult",
    "StepRecords",
    "Stepper",
    "antipodal_pairs",
    "bottle_starts",
    "check_near_surface",
    "clear_gripper_starts",
    "equilibrium_census",
    "evaluate_closure",
    "free_contact_starts",
    "grasp_closure",
    "gripper_starts",
    "initial_points",
    "reachable_equilibrium",
    "refine",
    "refine_batch",
    "refine_hand",
    "refine_hand_with_restarts",
    "refine_hand_batch",
    "run_refinement",
    "towel_roll_starts",
    "hand_starts",
    "settled_starts",
]
