"""The refinement loop: follow a control law until unit frictionless equilibrium.

One iteration, for every grasp of a batch at once::

    fingertip centres ──> Surface.query ──> residuals (f, m, Ĵ_f, Ĵ_m, K)
      ──> law: u̇ ──> desired displacement Δx* = h · L · u̇ (capped per contact at max_move · L)
      ──> stepper: new configuration (free contacts: x + Δx*, put back on the surface
          by the next query; a hand: the step QP of :mod:`graspqp.step`)

The :class:`Stepper` is the one seam between the laws and how contacts move: refinement of
free-floating contacts (the paper's Experiment 1, :mod:`~graspqp.refinement.free`) and of a
hand under limits (:mod:`~graspqp.refinement.hand`) share the loop, the stopping rule and
the result type.

Defaults (:class:`LoopSettings`; the paper gives no step size or stopping rule; chosen so
that every bundled object converges without tuning, see ``benchmarks/paper_experiment1.py``):

* ``step`` h = 0.05: displacement per iteration h · L · u̇, L the length scale (the
  surface's characteristic length by default: moments enter the laws as m / L and steps as
  h · L, so a grasp of a scaled copy of an object follows the scaled trajectory);
* ``max_move`` = 0.05: each contact's move capped at 0.05 · L;
* ``tol`` = 1e-4: converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol;
* ``max_steps`` = 2000;
* ``step_rule`` = "trust" (:mod:`~graspqp.refinement.step_rule`): how far to go along the
  law's direction, with up to ``escapes`` = 12 escapes per stalled free-contact grasp
  (:mod:`~graspqp.refinement.escapes`); "fixed" is the paper's fixed step.

With the step rule, one iteration is::

    current iterate (its query and residuals kept from when it was accepted)
      ──> law: u̇ (held crease contacts: sliding along the crease; a rough, idle free-contact
          grasp: the moment part gated, :mod:`~graspqp.refinement.moment_gate`) ──> Δx* = τ · h · L · u̇
      ──> stepper: trial configuration ──> Surface.query ──> trial residuals
      ──> rule: accept (the trial becomes the iterate) or reject (stay; τ shrinks)
      ──> stalled? escape (free contacts) or stop with an honest status

Each iteration costs one surface query; with ``step_rule="fixed"`` every trial is accepted
and the moves are those of the plain fixed-step loop. ``steps`` counts iterations (accepted
and rejected trials); ``outcome.accepted_steps`` counts moves. Statuses and the best feasible
grasp are those of :mod:`~graspqp.refinement.outcomes`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._linalg import norm
from .._validate import (
    MAX_MOVE_MAX, MAX_SEED, MAX_STEPS, STEP_MAX, TOL_MAX, as_count, as_float_array, as_instance, as_length, as_positive,
    check_finite,
)
from ..errors import InvalidInputError
from ..laws import Law
from ..residuals import Residuals
from ..surfaces.base import Surface
from ..surfaces.creases import crossed_crease
from .crease_contacts import FREE_SHEET_TOUCH, HAND_SHEET_TOUCH, SheetMemory, Sliding
from .escapes import escape_contacts
from .result import RefineResult
from .step_rule import StepRule, get_step_rule
from .moment_gate import MomentGate
from .trace import Iterate, RunLog

__all__ = [
    "CONTACT_TOLERANCE",
    "DEFAULT_ESCAPES",
    "DEFAULT_MAX_MOVE",
    "DEFAULT_MAX_STEPS",
    "DEFAULT_STEP",
    "DEFAULT_STEP_RULE",
    "DEFAULT_TOL",
    "MAX_INITIAL_OFFSET",
    "LoopSettings",
    "Stepper",
    "check_near_surface",
    "run_refinement",
]

Array = NDArray[np.float64]

DEFAULT_STEP = 0.05
DEFAULT_MAX_MOVE = 0.05
DEFAULT_TOL = 1e-4
DEFAULT_MAX_STEPS = 2000
MAX_ESCAPES = 1000
"""Most escapes per stalled grasp accepted."""
DEFAULT_STEP_RULE = "trust"
#: Escapes per stalled free-contact grasp (:mod:`graspqp.refinement.escapes`).
DEFAULT_ESCAPES = 12
#: Default contact tolerance, as a fraction of L: a fingertip farther than this from the surface
#: is not in contact (a converged grasp becomes "off_surface"; no closure verdict there).
CONTACT_TOLERANCE = 0.01
#: Initial contacts farther than this (times L) from the surface are refused as "off the surface".
MAX_INITIAL_OFFSET = 0.1


@dataclass(frozen=True)
class LoopSettings:
    """The loop's step size and stopping rule, validated on construction.

    Attributes:
        step: 0 < h ≤ STEP_MAX = 1, dimensionless; each iteration moves contacts by h · L · u̇.
        max_move: 0 < max_move ≤ MAX_MOVE_MAX = 1, cap on each contact's move per iteration, as a fraction of L.
        tol: 0 < tol ≤ TOL_MAX = 1; converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol.
        max_steps: iteration budget, an integer 0 ≤ max_steps ≤ MAX_STEPS = 10⁷ (histories
            grow with the steps taken, so a large budget costs nothing until it is used).
        step_rule: "trust" (default), "fixed", or a :class:`~graspqp.refinement.step_rule.StepRule`.
        escapes: escapes allowed per stalled free-contact grasp (an integer 0 … MAX_ESCAPES = 10³).
        seed: seeds each grasp's escape generator (grasp i uses ``seed + i``), an integer 0 … 2⁶².

    Raises:
        InvalidInputError: a step, max_move or tol outside its range, or a max_steps or escapes
            or seed that is not an integer within its range.
        UnknownNameError: an unknown step rule name.
    """

    step: float = DEFAULT_STEP
    max_move: float = DEFAULT_MAX_MOVE
    tol: float = DEFAULT_TOL
    max_steps: int = DEFAULT_MAX_STEPS
    step_rule: Any = DEFAULT_STEP_RULE
    escapes: int = DEFAULT_ESCAPES
    seed: int = 0

    def __post_init__(self) -> None:
        as_positive(self.step, "step", high=STEP_MAX)
        as_positive(self.max_move, "max_move", high=MAX_MOVE_MAX)
        as_positive(self.tol, "tol", high=TOL_MAX)
        object.__setattr__(self, "max_steps", as_count(self.max_steps, "max_steps", high=MAX_STEPS))
        object.__setattr__(self, "escapes", as_count(self.escapes, "escapes", high=MAX_ESCAPES))
        object.__setattr__(self, "seed", as_count(self.seed, "seed", high=MAX_SEED))
        get_step_rule(self.step_rule)  # an unknown name fails here, not mid-run


class Stepper(ABC):
    """How a configuration moves the contacts: the seam between law and mechanism.

    A configuration is a (n,) vector per grasp (a batch is (B, n)); the stepper says
    where its fingertip centres are and how it realizes a desired displacement.
    """

    contact_count: int
    #: True when the fingertips are the surface projections by construction (free contacts):
    #: their distance from the surface is 0 whatever the state vector holds.
    projects: bool = False

    @abstractmethod
    def initial_state(self, initial: NDArray[np.float64]) -> NDArray[np.float64]:
        """(B, n) configurations from the caller's ``initial`` argument."""

    @abstractmethod
    def fingertips(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """(B, k, 3) fingertip centres of (B, n) configurations."""

    @abstractmethod
    def advance(
        self,
        state: NDArray[np.float64],
        indices: NDArray[np.int64],
        residuals: Residuals,
        distance: NDArray[np.float64],
        desired: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """(b, n) next configurations of the b active grasps.

        Args:
            state: (b, n) current configurations of the active grasps.
            indices: (b,) their positions in the whole batch (for per-grasp state).
            residuals: residuals at the current fingertip centres (projected on the surface).
            distance: (b, k) signed distance of the fingertip centres from the surface.
            desired: (b, k, 3) the law's displacement Δx* for each contact (tangent).
        """

    def halted(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """(b,) which of these grasps the stepper could not move and has stopped (none by default)."""
        return np.zeros(indices.shape[0], dtype=bool)

    def halt_status(self, index: int) -> str:
        """The status a halted grasp ends with (e.g. "solver_failed")."""
        return "halted"

    def contact_tolerance_for(self, length_scale: float) -> float:
        """Metres: a fingertip with |d| above it is not in contact (default CONTACT_TOLERANCE · L)."""
        return CONTACT_TOLERANCE * length_scale

    def binding(self, index: int) -> tuple[tuple[str, ...], ...]:
        """Per step taken so far, the labels of the limits binding for grasp ``index`` (none by default)."""
        return ()

    def relaxing(self, indices: NDArray[np.int64], above: float = 0.0) -> NDArray[np.bool_]:
        """(b,) whose last step relaxed a violated limit row by more than ``above`` (its motion
        restores a limit; none by default)."""
        return np.zeros(indices.shape[0], dtype=bool)

    def finish(self, index: int, result: RefineResult, surface: Surface) -> RefineResult:
        """Complete grasp ``index``'s result with the stepper's own records and checks (none by default)."""
        return result


def check_near_surface(
    surface: Surface, fingertips: NDArray[np.float64], scale: float, what: str, advice: str, argument: str
) -> None:
    """Refuse (B, k, 3) starting fingertips farther than MAX_INITIAL_OFFSET · L from the surface.

    Raises:
        InvalidInputError: naming the first such fingertip, its distance, and ``advice``; or
            arguments of the wrong type or shape.
    """
    as_instance(surface, Surface, "surface")
    fingertips = as_float_array(fingertips, argument if isinstance(argument, str) else "fingertips")
    for text, label in ((what, "what"), (advice, "advice"), (argument, "argument")):
        if not isinstance(text, str):
            raise InvalidInputError(f"{label} must be a string, got {type(text).__name__}", label)
    if fingertips.ndim != 3 or fingertips.shape[2] != 3:
        raise InvalidInputError(f"{argument} must have shape (B, k, 3), got {fingertips.shape}", argument)
    check_finite(fingertips, argument)
    scale = as_positive(scale, "scale")
    distance = surface.signed_distance(fingertips.reshape(-1, 3)).reshape(fingertips.shape[:2])
    far = np.abs(distance) > MAX_INITIAL_OFFSET * scale
    if np.any(far):
        grasp, contact = (int(i) for i in np.argwhere(far)[0])
        raise InvalidInputError(
            f"{what} {contact} of grasp {grasp} is {distance[grasp, contact]:.4g} m from the surface "
            f"(more than {MAX_INITIAL_OFFSET:g} x L = {MAX_INITIAL_OFFSET * scale:.4g} m); {advice}",
            argument,
        )



def run_refinement(
    surface: Surface,
    stepper: Stepper,
    state: NDArray[np.float64],
    law: Law,
    settings: LoopSettings | None = None,
    length_scale: float | None = None,
) -> list[RefineResult]:
    """The loop of the module docstring, shared by every stepper, for a (B, n) batch of validated configurations.

    Grasps that converge are frozen; so are grasps the stepper halts (:meth:`Stepper.halted`)
    and grasps the step rule stalls once their escapes are spent; the rest go on until
    ``settings.max_steps``. Each result is completed by :meth:`Stepper.finish`.

    Args:
        settings: h, max_move, tol, max_steps, step rule, escapes (default :class:`LoopSettings`).
        length_scale: L in metres (default ``surface.characteristic_length``).

    The function is long because it is the loop's single owner of the per-grasp bookkeeping
    (which grasps are active, finishing, escaping); every decision is delegated to the rule,
    the stepper, :mod:`~graspqp.refinement.crease_contacts` and :mod:`~graspqp.refinement.outcomes`.
    """
    as_instance(surface, Surface, "surface")
    as_instance(stepper, Stepper, "stepper")
    as_instance(law, Law, "law")
    settings = LoopSettings() if settings is None else as_instance(settings, LoopSettings, "settings")
    state = as_float_array(state, "state")
    if state.ndim != 2 or state.shape[0] < 1:
        raise InvalidInputError(f"state must have shape (B, n) with B >= 1, got {state.shape}", "state")
    check_finite(state, "state")
    scale = surface.characteristic_length if length_scale is None else as_length(length_scale, "length_scale")
    batch, count, tol = state.shape[0], stepper.contact_count, settings.tol
    rule = get_step_rule(settings.step_rule, hand=not stepper.projects, max_steps=settings.max_steps)
    rule.start(batch, tol, settings.step * scale)
    log = RunLog(batch, settings.max_steps, count, state.shape[1], stepper.contact_tolerance_for(scale))
    touch = (FREE_SHEET_TOUCH if stepper.projects else HAND_SHEET_TOUCH) * scale
    sheets = SheetMemory(batch, count, surface, touch, free=stepper.projects) if rule.creases else None
    can_escape = settings.escapes > 0 and stepper.projects
    gate = MomentGate(law, batch) if rule.classifies and stepper.projects else None
    active = np.arange(batch)
    if not stepper.projects:  # a hand's run is many small queries: worth the compiled search's start-up
        surface.prefer_compiled()
    now = Iterate.query(surface, stepper, state.copy(), scale)
    move_cap = settings.max_move * scale
    for iteration in range(settings.max_steps + 1):
        log.record(iteration, active, now)
        done = (now.residuals.force_error <= tol) & (now.residuals.moment_error <= tol)
        now, sliding, at_crease = _creases(sheets, log, active, now, iteration, rule, done, tol, scale)
        done |= at_crease
        last = iteration == settings.max_steps
        if np.any(done):
            log.finish(active, done, iteration, now, ["converged"] * int(done.sum()))
        if last:
            _stop(log, stepper, active, ~done, iteration, now, "budget" if rule.classifies else "max_steps")
        keep = ~done & (not last)
        if not np.any(keep):
            break
        active, now = active[keep], now.take(keep)
        followed = law if gate is None else gate.law_for(rule, active, now.residuals.force_error)
        raw = (sliding.take(keep).displacement(followed, now.residuals) if sliding is not None
               else followed.displacement(now.residuals))
        desired = settings.step * scale * raw
        # Cap each contact's move: the law is built from local measurements only.
        lengths = norm(desired)
        desired *= np.minimum(1.0, move_cap / np.maximum(lengths, 1e-300))[..., None]
        rule.observe(active, np.max(np.minimum(lengths, move_cap), axis=1), now.residuals.points)
        desired *= rule.scale[active][:, None, None]
        if np.any(rule.scale[active] > 1.0):  # a grown τ (flat facets) keeps the per-contact cap
            grown = norm(desired)
            desired *= np.minimum(1.0, move_cap / np.maximum(grown, 1e-300))[..., None]
        trial_state = stepper.advance(now.state, active, now.residuals, now.distance, desired)
        # A stepper may stop a grasp it cannot move (e.g. no QP backend solved its step):
        # it ends here, where it is, with the stepper's status.
        halted = stepper.halted(active)
        if np.any(halted):
            log.finish(active, halted, iteration, now, [stepper.halt_status(int(i)) for i in active[halted]])
            active, now, trial_state = active[~halted], now.take(~halted), trial_state[~halted]
            if not active.size:
                break
        trial = Iterate.query(surface, stepper, trial_state, scale, hint=now.feature.reshape(-1))
        accept = _decide(rule, stepper, active, now, trial)
        log.accepted[active[accept]] += 1
        if sheets is not None:
            crossed = crossed_crease(now.residuals.points, trial.residuals.points, now.residuals.normals,
                                     trial.residuals.normals, sheets.radius) & accept[:, None]
            sheets.remember(active, crossed, iteration + 1)
            rule.crossed(active, crossed.any(axis=1))
        now = trial if bool(np.all(accept)) else now.merge(accept, trial)
        stalled = rule.stalled(active)
        if not np.any(stalled):
            continue
        used = np.array([log.escapes(int(i)) for i in active])
        escaping = stalled & can_escape & (used < settings.escapes)
        if np.any(escaping):
            now = _escape(surface, stepper, rule, log, active, now, escaping, iteration + 1, scale, settings.seed)
        stopping = stalled & ~escaping
        if np.any(stopping):
            log.record(iteration + 1, active[stopping], now.take(stopping))
            _stop(log, stepper, active, stopping, iteration + 1, now, "stalled")
            active, now = active[~stopping], now.take(~stopping)
            if not active.size:
                break
    return [stepper.finish(index, result, surface) for index, result in enumerate(log.results(law, scale, rule.name))]


def _decide(rule: StepRule, stepper: Stepper, active: NDArray[np.int64], now: Iterate,
            trial: Iterate) -> NDArray[np.bool_]:
    """The rule's verdict on each trial, from (‖f‖, ‖m‖/L) and (hands) the deepest penetration."""
    current = np.stack([now.residuals.force_error, now.residuals.moment_error], axis=1)
    trial_pair = np.stack([trial.residuals.force_error, trial.residuals.moment_error], axis=1)
    if stepper.projects:
        return rule.decide(active, current, trial_pair)
    depth = np.maximum(-now.distance, 0.0).max(axis=1)
    # A step that restores a limit violated by more than the depth bound moves the hand whatever
    # Δx* is: it is not judged by how deep it leaves a fingertip (shrinking τ would not change it,
    # and rejecting it would leave the hand in the violation: e.g. a palm started below the
    # table). A step relaxing a row by microns (a linearization error) is the law's step: judged.
    bound = float(getattr(rule, "max_penetration", 0.0))
    trial_depth = np.where(stepper.relaxing(active, bound), 0.0, np.maximum(-trial.distance, 0.0).max(axis=1))
    return rule.decide(active, current, trial_pair, depth, trial_depth)


def _creases(sheets: SheetMemory | None, log: RunLog, active: NDArray[np.int64], now: Iterate, iteration: int,
             rule: StepRule, done: NDArray[np.bool_], tol: float,
             scale: float) -> tuple[Iterate, Sliding | None, NDArray[np.bool_]]:
    """(the iterate, the sliding motion of held contacts or None, which grasps are in crease equilibrium)."""
    at_crease = np.zeros(active.shape[0], dtype=bool)
    if sheets is None:
        return now, None, at_crease
    held = {key: cone for key, cone in sheets.held(active, now, iteration, rule.since_mark).items()
            if not done[key[0]]}
    if not held:
        return now, None, at_crease
    now, at_crease, sliding, creased = sheets.equilibrium(now, held, tol, scale, log.touching(now))
    if np.any(at_crease):
        # The generalized residuals are this iterate's: what its history ends with, and its best.
        log.record(iteration, active[at_crease], now.take(at_crease))
        for row, contacts in creased.items():
            log.crease_contacts[int(active[row])] = contacts
    return now, sliding, at_crease


def _stop(log: RunLog, stepper: Stepper, active: NDArray[np.int64], rows: NDArray[np.bool_], iteration: int,
          now: Iterate, reason: str) -> None:
    """End grasps ``rows`` that stalled or spent the budget, with their honest status.

    A hand with a limit other than the step bound binding on its last 6 steps is
    ``held_by_limit`` (naming the limits); otherwise a stall is ``stalled`` and a budget end
    :func:`~graspqp.refinement.outcomes.classify_budget_end`'s verdict. ``reason`` "max_steps"
    (the fixed rule) reports every budget end as "max_steps".
    """
    if not np.any(rows):
        return
    if reason == "max_steps":
        log.finish(active, rows, iteration, now, ["max_steps"] * int(rows.sum()))
        return
    statuses = []
    for index in active[rows].tolist():
        recent = stepper.binding(index)[-6:]
        labels = tuple(sorted({label for step in recent for label in step if not label.startswith("step")}))
        if labels:
            log.held_by[index] = labels
            statuses.append("held_by_limit")
        elif reason == "stalled":
            statuses.append("stalled")
        else:
            statuses.append(log.budget_status(index, iteration))
    log.finish(active, rows, iteration, now, statuses)


def _escape(surface: Surface, stepper: Stepper, rule: StepRule, log: RunLog, active: NDArray[np.int64],
            now: Iterate, rows: NDArray[np.bool_], iteration: int, scale: float, seed: int) -> Iterate:
    """Move the stalled free-contact grasps ``rows`` by their next escape and re-query them."""
    moved = now.state.copy()
    for row in np.flatnonzero(rows).tolist():
        index = int(active[row])
        attempt = log.escapes(index)
        rng = np.random.default_rng(seed + index + 7919 * attempt)
        points = escape_contacts(surface, now.residuals.points[row], now.residuals.normals[row],
                                 now.residuals.tangents[row], attempt, scale, rng)
        moved[row] = points.reshape(-1)
        log.escape_steps[index].append(iteration)
        rule.restart(index)
    return now.merge(rows, Iterate.query(surface, stepper, moved, scale))
