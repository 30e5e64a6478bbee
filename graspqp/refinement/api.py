"""The one entry point: :func:`refine` (one grasp) and :func:`refine_batch` (a batch in one loop).

Both validate their arguments once, choose the stepper — free-floating contacts, or the
step QP when a hand, limits or a solver is given — run :func:`~graspqp.refinement.run_refinement`,
and judge every final grasp with the closure settings (``closure=None`` skips that).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import MAX_RESTARTS, as_count, as_float_array, as_length
from ..errors import InvalidInputError
from ..hands.base import Hand
from ..laws import LawLike, get_law
from ..limits.base import Limit
from ..step import StepSettings
from ..surfaces.base import Surface
from .closure import ClosureSettings, evaluate_closure
from .compiled_free import COMPILED_SURFACES, compiled_free_refinement
from .free import FreeContactStepper, initial_points
from .hand import QPStepper
from .loop import (
    DEFAULT_MAX_MOVE,
    DEFAULT_MAX_STEPS,
    DEFAULT_STEP,
    DEFAULT_ESCAPES,
    DEFAULT_STEP_RULE,
    DEFAULT_TOL,
    LoopSettings,
    Stepper,
    check_near_surface,
    run_refinement,
)
from .result import RefineResult

__all__ = ["hand_restarts", "refine", "refine_batch", "table_height_of"]


def _stepper(
    surface: Surface, initial: ArrayLike, hand: Any, limits: Sequence[Limit] | None, solver: Any,
    step_settings: StepSettings | None, contact_tolerance: float | None, record_problems: bool,
) -> tuple[Stepper, NDArray[np.float64], str]:
    """(the stepper, its validated (B, n) initial state, what a start is called in errors)."""
    uses_qp = record_problems or any(
        option is not None for option in (hand, limits, solver, step_settings, contact_tolerance)
    )
    if not uses_qp:
        points = initial_points(initial)
        stepper = FreeContactStepper(points.shape[1])
        return stepper, stepper.initial_state(points), "initial contact"
    if hand is None:
        # Limits or a solver without a hand: free contacts (q = positions, J = I) under the step QP.
        from ..hands import FreeContacts

        points = initial_points(initial)
        hand = FreeContacts(points.shape[1], fingertip_radius=surface.fingertip_radius)
        initial = points.reshape(points.shape[0], -1)
    elif not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
    if limits is None:
        from ..limits import default_limits

        limits = default_limits(hand, surface)
    stepper = QPStepper(hand, list(limits), solver, step_settings, record_problems, contact_tolerance)
    return stepper, stepper.initial_state(initial), "fingertip"


_ADVICE = {
    "initial contact": ("give contacts on or near the surface (surface.project(points) puts them on it)", "initial"),
    "fingertip": ("start with the fingertips on or near the object (e.g. TwoFingerGripper.from_contacts)",
                  "initial_configuration"),
}


def refine_batch(
    surface: Surface,
    initial: ArrayLike,
    law: LawLike = "exact",
    *,
    hand: Hand | None = None,
    limits: Sequence[Limit] | None = None,
    solver: Any = None,
    step: float = DEFAULT_STEP,
    max_move: float = DEFAULT_MAX_MOVE,
    tol: float = DEFAULT_TOL,
    max_steps: int = DEFAULT_MAX_STEPS,
    length_scale: float | None = None,
    closure: ClosureSettings | None = ClosureSettings(),
    step_settings: StepSettings | None = None,
    contact_tolerance: float | None = None,
    record_problems: bool = False,
    step_rule: Any = None,
    escapes: int = DEFAULT_ESCAPES,
    restarts: int | None = None,
    restart_seed: int = 0,
) -> list[RefineResult]:
    """Refine a batch of grasps on ``surface`` in one loop: free-floating contacts, or a hand under limits.

    Without ``hand``, ``limits``, ``solver`` (or the other step-QP options) the contacts
    float freely (the paper's Experiment 1): each step moves them by the law's displacement
    and puts them back on the surface. With any of them, every step is the QP of
    :mod:`graspqp.step` (½‖J Δq − Δx*‖² + ½λ‖Δq‖² under the limits), solved by ``solver``.

    Args:
        surface: the surface the contacts (fingertip centres) move on (with a hand, its
            fingertip radius should be the hand's).
        initial: (B, k, 3) (or one (k, 3)) initial contacts, k >= 2, on or near the surface
            (they are put on it first; farther than 0.1 L is an error) — or, with ``hand``,
            (B, n) (or one (n,)) hand configurations, fingertips on or near the surface.
        law: a :class:`~graspqp.laws.Law` or its name: "force", "moment", "exact",
            "approximate", "switching".
        hand: a :class:`~graspqp.hands.Hand` (``FreeContacts``, ``TwoFingerGripper``).
        limits: the :mod:`graspqp.limits` to obey; None for
            :func:`graspqp.limits.default_limits` of the hand and the surface (joint, step,
            aperture, and collision with the object if the hand has a palm or links).
        solver: QP backend name or :class:`~graspqp.solvers.QPSolver` (None: the default).
        step: h, dimensionless; each iteration moves contacts by h · L · u̇.
        max_move: cap on each contact's move per iteration, as a fraction of L.
        tol: converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol.
        max_steps: iteration budget, 0 … 10⁷ (histories grow with the steps taken).
        length_scale: L in metres within [10⁻⁶, 10³] (default: ``surface.characteristic_length``).
        closure: friction model for the final grasp's force-closure verdict and ε
            (default μ = 0.5, soft contacts, 8 edges); None skips it.
        step_settings: the step QP's weights (:class:`~graspqp.step.StepSettings`).
        contact_tolerance: with the step QP, a converged grasp whose fingertips end farther
            than this from the surface (m; default 0.01 L) is reported ``"off_surface"``.
        record_problems: keep every step's QPProblem in ``result.step_records.problems``.
        step_rule: how far to go along the law's direction (:mod:`graspqp.refinement.step_rule`):
            "trust" (the step shrinks when progress stops, stalls are detected, creases of the
            offset surface treated, stalled free contacts escape) or "fixed" (the paper's fixed
            step). Default (None): "trust", except for free contacts on a sphere or an
            ellipsoid, which get "fixed". Trust's progress tests are judged on the motion (a
            short patience where moves cross creases of the offset surface, reverse, or barely
            move; a long one on a smooth flow), so there it keeps τ = 1 and gives the fixed
            step's runs bit for bit (every Experiment 1 history), and the fixed step runs in
            the compiled loop (:mod:`graspqp.refinement.compiled_free`), ~100x faster. With a
            hand, trust's fingertip bound (≤ 0.5 mm inside the object) applies on every surface.
        escapes: escapes per stalled free-contact grasp (:mod:`graspqp.refinement.escapes`).
        restarts: with a hand, the restarts per trial within ``max_steps``
            (:func:`~graspqp.refinement.refine_hand_with_restarts`, the table read off
            ``limits``' :class:`~graspqp.limits.TablePlane`): at reachable antipodal pairs for
            a two-contact hand with an aperture range, else at free-contact equilibria placed
            by inverse kinematics (three fingertips). Default (None):
            :data:`~graspqp.refinement.hand_escapes.DEFAULT_HAND_RESTARTS` = 3 for the gripper
            (``TwoFingerGripper``), as ``mesh-grasp refine --hand gripper`` and datasets; 0 for
            free contacts and hands from models. ``restarts=0`` is the plain loop (one attempt
            of ``max_steps``).
        restart_seed: the restart pool's seed (``mesh-grasp refine --seed S`` seeds trial i with
            ``graspqp.app.commands.refine.restart_seed(S, i)``; pass that for the CLI's trial).

    Returns:
        One :class:`~graspqp.refinement.RefineResult` per grasp, in order, with
        ``converged``, ``status`` (:data:`~graspqp.refinement.outcomes.STATUSES`),
        ``points``, ``normals``, ``steps``, ``history`` (per iteration ‖f‖ and ‖m‖/L) of the
        last iterate, ``final`` and ``best`` (the best feasible grasp and its step),
        ``outcome`` (accepted steps, escapes, held_by, crease contacts),
        ``closure`` (``is_force_closure``, ``margin``, ``rank``) and ``quality`` (``epsilon``,
        ``status``) of the best grasp and, with the step QP, ``step_records``
        (:class:`~graspqp.refinement.StepRecords`: binding limits, slack and solver
        statistics per step).

    Raises:
        InvalidInputError: bad shapes, NaN, fewer than two contacts, contacts off the
            surface, non-positive settings.
        UnknownNameError: an unknown law or solver name.
    """
    if not isinstance(surface, Surface):
        raise InvalidInputError(f"surface must be a graspqp Surface, got {type(surface).__name__}", "surface")
    restarts = hand_restarts(hand, restarts)
    if restarts:
        from .hand_escapes import refine_hand_with_restarts

        # Validated as the plain loop does, so errors name the same argument.
        configurations = hand.check_configuration(initial, "initial_configuration")
        return refine_hand_with_restarts(
            surface, configurations, law, hand=hand, limits=limits, table_height=table_height_of(limits),
            max_steps=max_steps, restarts=restarts, seed=restart_seed, closure=closure, solver=solver, step=step,
            max_move=max_move, tol=tol, length_scale=length_scale, step_settings=step_settings,
            contact_tolerance=contact_tolerance, record_problems=record_problems, step_rule=step_rule, escapes=escapes)
    if step_rule is None:
        # Free contacts on a sphere or an ellipsoid: trust would give the fixed step's runs bit
        # for bit (a smooth flow keeps τ = 1), and the fixed step runs compiled.
        free = hand is None and limits is None and solver is None
        step_rule = "fixed" if free and type(surface) in COMPILED_SURFACES else DEFAULT_STEP_RULE
    settings = LoopSettings(step, max_move, tol, max_steps, step_rule, escapes)
    scale = surface.characteristic_length if length_scale is None else as_length(length_scale, "length_scale")
    law_instance = get_law(law)
    stepper, state, what = _stepper(surface, initial, hand, limits, solver, step_settings, contact_tolerance,
                                    record_problems)
    advice, argument = _ADVICE[what]
    check_near_surface(surface, stepper.fingertips(state), scale, what, advice, argument)
    # Free contacts on a sphere or an ellipsoid: the compiled loop (numba), when it applies.
    results = compiled_free_refinement(surface, stepper, state, law_instance, settings, scale)
    if results is None:
        results = run_refinement(surface, stepper, state, law_instance, settings, scale)
    if closure is not None:
        evaluate_closure(surface, results, closure)
    return results


def hand_restarts(hand: Any, restarts: Any) -> int:
    """The restarts a run of ``hand`` gets: ``restarts``, or by default (None)
    :data:`~graspqp.refinement.hand_escapes.DEFAULT_HAND_RESTARTS` for the two-finger gripper and
    0 otherwise, as ``mesh-grasp refine`` and datasets (a hand from a model restarts only when
    asked: at antipodal pairs with a virtual finger, at placed equilibria with three fingertips).

    Raises:
        InvalidInputError: not a count 0 … MAX_RESTARTS, or restarts > 0 for free contacts (no hand to re-place).
    """
    from ..hands.free import FreeContacts
    from ..hands.gripper import TwoFingerGripper
    from .hand_escapes import DEFAULT_HAND_RESTARTS

    if restarts is None:
        return DEFAULT_HAND_RESTARTS if isinstance(hand, TwoFingerGripper) else 0
    count = as_count(restarts, "restarts", high=MAX_RESTARTS)
    if count and (not isinstance(hand, Hand) or isinstance(hand, FreeContacts)):
        raise InvalidInputError(
            f"restarts={count} needs a hand to re-place, got "
            f"{type(hand).__name__ if hand is not None else 'free contacts'}; pass restarts=0", "restarts")
    return count


def table_height_of(limits: Sequence[Limit] | None) -> float | None:
    """z (m) of the highest :class:`~graspqp.limits.TablePlane` a collision limit in ``limits`` watches (None: none)."""
    from ..limits import TablePlane

    heights = [float(obstacle.height) for limit in limits or () for obstacle in getattr(limit, "obstacles", ())
               if isinstance(obstacle, TablePlane)]
    return max(heights) if heights else None


def _one_grasp(initial: ArrayLike, hand: Any) -> Any:
    """``initial`` as a batch of one grasp; InvalidInputError for a batch (refine_batch's job)."""
    try:
        array = as_float_array(initial, "initial")
    except InvalidInputError:
        return initial  # refine_batch says what is wrong with it
    if hand is None:
        if array.ndim == 3 and array.shape[0] != 1:
            raise InvalidInputError("refine() takes one grasp (k, 3); use refine_batch() for (B, k, 3)", "initial")
        return array
    if array.ndim != 1:
        raise InvalidInputError(
            f"with a hand, refine() takes one (n,) configuration, got shape {array.shape}; "
            "use refine_batch() for (B, n)", "initial")
    return array[None]


def refine(surface: Surface, initial: ArrayLike, law: LawLike = "exact", **options: Any) -> RefineResult:
    """Refine one grasp: :func:`refine_batch` of the one (k, 3) contacts or (n,) hand configuration ``initial``.

    Takes every keyword of :func:`refine_batch` (``hand=``, ``limits=``, ``solver=``, ``step=``,
    ``max_move=``, ``tol=``, ``max_steps=``, ``length_scale=``, ``closure=``, ``restarts=``, ...)
    and returns its one :class:`~graspqp.refinement.RefineResult`. With a two-finger hand it
    restarts by default (``restarts=3``, as the CLI); ``restarts=0`` is the plain loop.

    Raises:
        InvalidInputError: a batch (use :func:`refine_batch`), and everything :func:`refine_batch` refuses.
    """
    return refine_batch(surface, _one_grasp(initial, options.get("hand")), law, **options)[0]
