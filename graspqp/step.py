"""Every controller step a QP: follow the law's displacement as closely as the hand's limits allow.

For a hand at configuration q with fingertip Jacobian J (3k x n), the step Δq solves

    minimise    ½ ‖J Δq − Δx*‖² + ½ λ Δqᵀ diag(M) Δq + ½ ν ‖Nᵀ Δq‖²
    subject to  lower ≤ Δq ≤ upper                (joint and step limits: box bounds)
                G Δq ≤ h                          (aperture and collision rows)

where Δx* stacks each contact's desired displacement

    Δx*ᵢ = (the law's tangent displacement)ᵢ − g · dᵢ · n̂ᵢ,

dᵢ the signed distance of fingertip centre i from the surface it moves on and n̂ᵢ the
outward normal there: the normal term (gain g, default 1) pulls each fingertip centre back
onto the offset surface, so the fingertips keep touching lightly. M is the hand's
:attr:`~graspqp.hands.Hand.step_metric` and λ a small damping (default 1e-4). N is a basis
of the hand's null space (:meth:`~graspqp.hands.Hand.null_space`: steps that leave the
fingertips in place; for the gripper the spin about the fingertip line) and ν its extra
damping (default 1e-4 m² per unit²). Null-space steps do not change the tracking term, so
ν changes nothing without limits (the null component is 0 then anyway); it makes P well
conditioned (λ·ℓ² alone is 1e-6 on the gripper's spin, and interior-point and ADMM
backends then leave errors of 1e-5 to 1e-3 rad there, measured) while keeping the spin
cheap against tracking errors (ν/ℓ_palm² ≈ 0.006), so a limit is met by spinning the palm
rather than by leaving the law's path.

With no limit active the solution is the damped least-squares step
Δq = P⁻¹ Jᵀ Δx*, P = JᵀJ + λ diag M + ν N Nᵀ, i.e. the law's own motion up to O(λ)
(exactly for free contacts with λ = 0).

Staying feasible. Joint and step limits always admit Δq = 0 (:mod:`graspqp.limits.base`),
and so does every other row with h ≥ 0. Only rows with h < 0 — an aperture or collision
limit already violated (by more than 1e-9 m) — can make the QP infeasible. Those rows are
relaxed in two phases (lexicographic, no big penalty weights):

1. the *relaxation* QP (:func:`build_relaxation`) finds the smallest violations s* ≥ 0,

       minimise ½‖s‖² + ½ ε (Δqᵀ P Δq + 2 qᵀ Δq)   s.t.  G_soft Δq − s ≤ h_soft,
                                                      the other rows and bounds,

   (ε = 1e-3: among the least-violating steps, prefer the one that tracks the law);
2. the step QP with those rows moved to h_soft + s* (:func:`relaxed_step`), which is
   feasible by construction, is solved as usual.

So a violated limit gives way exactly as much as the step limits force it to, and the QP
moves as far back towards it as it can; the step reports each relaxed row's s* as slack.
(A single QP with penalized slack variables does the same in one solve, but the penalty
must dominate every multiplier, and such large weights make graspqp's relative optimality
re-check accept answers that are loose in the cheap directions: measured 0.5-10 %
objective errors from interior-point backends on recorded towel-roll steps.)

Building the problem (:func:`build_step`) is kept apart from solving it
(:func:`solve_step`, any backend of :mod:`graspqp.solvers`), so tests can inspect P, q, G,
h and the problems can be saved and re-solved by every backend.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from time import perf_counter
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_positive, check_finite
from .errors import InvalidInputError, NoSolutionFound
from .hands.base import Hand
from .laws import LawLike, get_law
from .limits.base import Box, Constraint, Limit
from .optim import QPProblem, SlackMap, soften
from .refine import (
    DEFAULT_MAX_MOVE,
    DEFAULT_MAX_STEPS,
    DEFAULT_STEP,
    DEFAULT_TOL,
    check_near_surface,
    RefineResult,
    Stepper,
    _check_settings,
    run_refinement,
)
from .residuals import Residuals
from .surfaces.base import Surface, SurfacePoint

__all__ = [
    "StepSettings",
    "StepMetadata",
    "StepOutcome",
    "build_step",
    "build_relaxation",
    "relaxed_step",
    "solve_step",
    "QPStepper",
    "refine_hand",
    "refine_hand_batch",
]

Array = NDArray[np.float64]

#: Soft rows violated by less than this (metres, at Δq = 0) count as met and are not softened.
_MET = 1e-9


@dataclass(frozen=True)
class StepSettings:
    """Weights of the step QP.

    Attributes:
        damping: λ ≥ 0, weight of ½ Δqᵀ diag(M) Δq (M the hand's step metric).
        null_damping: ν ≥ 0, weight of ½ ‖Nᵀ Δq‖² on the hand's null space.
        normal_gain: g in [0, 1], fraction of the fingertip's distance from the surface
            corrected per step.
        relaxation_weight: ε > 0, weight of the tracking objective in the relaxation QP.
    """

    damping: float = 1e-4
    null_damping: float = 1e-4
    normal_gain: float = 1.0
    relaxation_weight: float = 1e-3

    def __post_init__(self) -> None:
        as_positive(self.damping, "damping", allow_zero=True)
        as_positive(self.null_damping, "null_damping", allow_zero=True)
        gain = as_positive(self.normal_gain, "normal_gain", allow_zero=True)
        if gain > 1.0:
            raise InvalidInputError(f"normal_gain must be in [0, 1], got {self.normal_gain!r}", "normal_gain")
        as_positive(self.relaxation_weight, "relaxation_weight")


@dataclass
class StepMetadata:
    """What :func:`build_step` built, to read a solution back and to report it.

    Attributes:
        n: the hand's step dimension (the QP may have more variables: slacks).
        jacobian: (3k, n) J.
        target: (3k,) Δx*, the law's displacement plus the normal term.
        tangent: (3k,) the law's part of Δx*.
        constraint: the G rows (aperture, collision...).
        box: the box bounds from joint and step limits.
        soft_rows: indices of the rows of ``constraint`` violated at Δq = 0 (h < −1e-9),
            to be relaxed before solving (:func:`build_relaxation`).
        settings: the weights the problem was built with.
        info: what the limits reported (distances, aperture).
    """

    n: int
    jacobian: Array
    target: Array
    tangent: Array
    constraint: Constraint
    box: Box
    soft_rows: tuple[int, ...] = ()
    settings: StepSettings = field(default_factory=StepSettings)
    info: dict[str, Any] = field(default_factory=dict)

    def unconstrained(self, damping: float, metric: Array, null_space: Array | None = None,
                      null_damping: float = 0.0) -> Array:
        """(n,) the damped least-squares step P⁻¹ Jᵀ Δx*, P = JᵀJ + λ diag M + ν N Nᵀ (no limits)."""
        J = self.jacobian
        P = J.T @ J + damping * np.diag(metric)
        if null_space is not None and null_space.shape[1]:
            P = P + null_damping * (null_space @ null_space.T)
        return np.linalg.solve(P, J.T @ self.target)


@dataclass
class StepOutcome:
    """One solved step.

    Attributes:
        dq: (n,) the step, checked by graspqp's re-check.
        binding: labels of the limits binding at the solution (rows and box sides).
        slack: {label: s*} of the relaxed rows: how far each violated row had to give.
        backend, status: the solver backend whose answer was accepted, and its status.
        build_time: seconds to build the QP (limits included), solve_time: the backend's
            build+solve seconds, check_time: graspqp's re-check, fell_back: an earlier
            backend's answer was rejected.
        problem: the QP finally solved (the relaxed one when rows were relaxed).
    """

    dq: Array
    binding: tuple[str, ...]
    slack: dict[str, float]
    backend: str
    status: str
    build_time: float
    solve_time: float
    check_time: float
    fell_back: bool
    problem: QPProblem | None = None


def _as_array(value: ArrayLike, name: str, shape: tuple[int, ...]) -> Array:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be numeric with shape {shape}", name) from None
    if array.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {array.shape}", name)
    check_finite(array, name)
    return array


def _build(
    hand: Hand,
    q: Array,
    normals: Array,
    distance: Array,
    desired: Array,
    limits: Sequence[Limit],
    settings: StepSettings,
) -> tuple[QPProblem, StepMetadata]:
    """build_step on validated arrays (the stepper's fast path)."""
    n = hand.dof
    J = hand._jacobian(q)
    tangent = desired.reshape(-1)
    target = tangent - settings.normal_gain * (distance[:, None] * normals).reshape(-1)
    P = J.T @ J
    if settings.damping:
        P[np.diag_indices(n)] += settings.damping * hand.step_metric
    if settings.null_damping:
        basis = hand._null_space(q)
        if basis.shape[1]:
            P += settings.null_damping * (basis @ basis.T)
    linear = -(J.T @ target)
    boxes, constraints = [], []
    for limit in limits:
        box = limit.box(hand, q)
        if box is not None:
            boxes.append(box)
        else:
            constraints.append(limit.compute(hand, q))
    box = Box.intersect(boxes, n)
    constraint = Constraint.stack(constraints, n)
    has_box = bool(np.isfinite(box.lower).any() or np.isfinite(box.upper).any())
    lower = box.lower if has_box else None
    upper = box.upper if has_box else None
    # Arrays built here (float64, right shapes, symmetric P): the trusted constructor skips
    # their conversions but still rejects bad values; every answer is re-checked as usual.
    if constraint.rows:
        problem = QPProblem.trusted(P, linear, constraint.G, constraint.h, lb=lower, ub=upper,
                                    row_labels=constraint.labels)
    else:
        problem = QPProblem.trusted(P, linear, lb=lower, ub=upper)
    # A row met to within rounding (a pair resting exactly at d_safe) is not a conflict.
    violated = np.flatnonzero(constraint.softenable & (constraint.h < -_MET))
    metadata = StepMetadata(n, J, target, tangent, constraint, box, tuple(int(i) for i in violated), settings,
                            info=dict(constraint.info))
    return problem, metadata


def build_relaxation(problem: QPProblem, metadata: StepMetadata) -> tuple[QPProblem, SlackMap]:
    """Phase 1 for a step with violated rows: the smallest violations s* (module docstring).

    Returns:
        (the relaxation QP over (Δq, s), the :class:`~graspqp.qp.SlackMap` that reads s).

    Raises:
        InvalidInputError: the step has no violated rows.
    """
    if not metadata.soft_rows:
        raise InvalidInputError("this step has no violated rows to relax", "metadata")
    weight = metadata.settings.relaxation_weight
    scaled = problem.replace(P=weight * problem.P, q=weight * problem.q)
    return soften(scaled, list(metadata.soft_rows), penalty=1.0)


def relaxed_step(problem: QPProblem, metadata: StepMetadata, slack: ArrayLike) -> QPProblem:
    """Phase 2: the step QP with each violated row moved out by its s* (and 1e-12 m more)."""
    amounts = np.maximum(np.asarray(slack, dtype=np.float64), 0.0)
    h = problem.h.copy()
    rows = list(metadata.soft_rows)
    h[rows] += amounts + 1e-12 + 1e-9 * amounts
    return problem.replace(h=h)


def build_step(
    hand: Hand,
    q: ArrayLike,
    surface_point: SurfacePoint,
    desired: ArrayLike,
    limits: Sequence[Limit] = (),
    *,
    settings: StepSettings | None = None,
) -> tuple[QPProblem, StepMetadata]:
    """The step QP for ``hand`` at ``q`` (see the module docstring), not solved.

    Args:
        hand: the hand.
        q: (n,) its configuration.
        surface_point: the surface query of its k fingertip centres (normals, distances).
        desired: (k, 3) the law's tangent displacement per contact (metres).
        limits: the limits to obey.
        settings: the QP's weights (:class:`StepSettings`).

    Returns:
        (the :class:`~graspqp.qp.QPProblem`, the :class:`StepMetadata` to read it back).
        When ``metadata.soft_rows`` is not empty the problem is infeasible or nearly so
        as built; :func:`solve_step` relaxes it first.

    Raises:
        InvalidInputError: shapes that do not match the hand, NaN, bad settings.
    """
    settings = settings or StepSettings()
    config = hand.check_configuration(q)
    if config.ndim != 1:
        raise InvalidInputError("build_step takes one configuration (n,)", "q")
    k = hand.contact_count
    if not isinstance(surface_point, SurfacePoint) or len(surface_point) != k:
        raise InvalidInputError(f"surface_point must be a SurfacePoint of the hand's {k} fingertips", "surface_point")
    displacement = _as_array(desired, "desired", (k, 3))
    for limit in limits:
        if not isinstance(limit, Limit):
            raise InvalidInputError(f"limits must be Limit instances, got {type(limit).__name__}", "limits")
    return _build(hand, config, surface_point.normal, surface_point.distance, displacement, tuple(limits), settings)


def _box_label(metadata: StepMetadata, name: str) -> str | None:
    """The limit label of a QP bound name "lb[j]"/"ub[j]" (None for slack bounds)."""
    side, index = name[:2], int(name[3:-1])
    if index >= metadata.n:
        return None
    labels = metadata.box.lower_labels if side == "lb" else metadata.box.upper_labels
    return labels[index] or name


def solve_step(problem: QPProblem, metadata: StepMetadata, solver: Any = None) -> StepOutcome:
    """Solve a step QP with :func:`graspqp.solvers.solve_qp` and read it back.

    Args:
        solver: a backend name, a :class:`~graspqp.solvers.QPSolver` (keep one for a
            trajectory: workspaces are reused), or None for the default with fallbacks.

    Raises:
        NoSolutionFound: no backend's answer passed the re-check.
    """
    from .solvers import solve_qp

    slack: dict[str, float] = {}
    relaxation_time = 0.0
    if metadata.soft_rows:
        relaxation, mapping = build_relaxation(problem, metadata)
        first = solve_qp(relaxation, solver)
        amounts = mapping.slacks(first.x)
        relaxation_time = first.build_time + first.solve_time
        problem = relaxed_step(problem, metadata, amounts)
        slack = {label: float(a) for label, a in zip(mapping.labels, amounts) if a > 1e-12}
    solution = solve_qp(problem, solver)
    binding: list[str] = []
    for name in solution.active:
        if name.startswith(("lb[", "ub[")):
            label = _box_label(metadata, name)
            if label is not None:
                binding.append(label)
        else:
            binding.append(name)
    dq = np.array(solution.x[: metadata.n], dtype=np.float64)
    return StepOutcome(
        dq=dq,
        binding=tuple(dict.fromkeys(binding)),
        slack=slack,
        backend=solution.backend,
        status=solution.status,
        build_time=0.0,
        solve_time=solution.build_time + solution.solve_time + relaxation_time,
        check_time=solution.check_time,
        fell_back=solution.fell_back,
        problem=problem,
    )


class _Record:
    """Per-grasp history kept by :class:`QPStepper`."""

    __slots__ = ("binding", "slack", "backend", "build_time", "solve_time", "check_time", "status", "stopped_at",
                 "message", "fell_back", "problems")

    def __init__(self) -> None:
        self.binding: list[tuple[str, ...]] = []
        self.slack: list[dict[str, float]] = []
        self.backend: list[str] = []
        self.build_time: list[float] = []
        self.solve_time: list[float] = []
        self.check_time: list[float] = []
        self.status = "running"
        self.stopped_at: int | None = None
        self.message = ""
        self.fell_back = 0
        self.problems: list[QPProblem] = []


class QPStepper(Stepper):
    """A :class:`graspqp.refine.Stepper` that moves a hand by the step QP.

    Each grasp's step is built (:func:`build_step`) and solved with one
    :class:`~graspqp.solvers.QPSolver` kept for the whole run. A step whose QP no backend
    solves (:class:`~graspqp.errors.NoSolutionFound`) stops that grasp where it is, with
    status ``"solver_failed"`` and the solver's message; nothing unchecked is ever applied.

    Args:
        hand: the hand.
        limits: its limits.
        solver: a backend name, a QPSolver, or None (default backend with fallbacks).
        settings: :class:`StepSettings`.
        record_problems: keep every step's QPProblem in ``details`` (for benchmarks).
    """

    def __init__(
        self,
        hand: Hand,
        limits: Sequence[Limit] = (),
        solver: Any = None,
        settings: StepSettings | None = None,
        record_problems: bool = False,
    ) -> None:
        from .solvers import QPSolver, make_solver

        if not isinstance(hand, Hand):
            raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
        for limit in limits:
            if not isinstance(limit, Limit):
                raise InvalidInputError(f"limits must be Limit instances, got {type(limit).__name__}", "limits")
        self.hand = hand
        self.limits = tuple(limits)
        self.contact_count = hand.contact_count
        self.settings = settings or StepSettings()
        self.solver = solver if isinstance(solver, QPSolver) else make_solver(solver)
        self.record_problems = record_problems
        self._records: dict[int, _Record] = {}

    def initial_state(self, initial: ArrayLike) -> NDArray[np.float64]:
        """(B, n) configurations from one (n,) configuration or a (B, n) batch."""
        state = self.hand.check_configuration(initial, "initial_configuration")
        return np.atleast_2d(state).copy()

    def fingertips(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.hand.fingertips(state)

    def _record(self, index: int) -> _Record:
        record = self._records.get(index)
        if record is None:
            record = self._records[index] = _Record()
        return record

    def step(self, q: Array, normals: Array, distance: Array, desired: Array, record: _Record) -> Array:
        """The next configuration of one grasp (q itself once the grasp has stopped)."""
        if record.status != "running":
            return q
        started = perf_counter()
        problem, metadata = _build(self.hand, q, normals, distance, desired, self.limits, self.settings)
        built = perf_counter() - started
        try:
            outcome = solve_step(problem, metadata, self.solver)
        except NoSolutionFound as error:
            record.status = "solver_failed"
            record.stopped_at = len(record.binding)
            record.message = str(error)
            return q
        record.binding.append(outcome.binding)
        record.slack.append(outcome.slack)
        record.backend.append(outcome.backend)
        record.build_time.append(built)
        record.solve_time.append(outcome.solve_time)
        record.check_time.append(outcome.check_time)
        record.fell_back += outcome.fell_back
        if self.record_problems:
            record.problems.append(outcome.problem)
        # q is the loop's own state and dq a re-checked (finite) step: no need to validate.
        return self.hand._integrate_checked(q, outcome.dq)

    def advance(
        self,
        state: NDArray[np.float64],
        indices: NDArray[np.int64],
        residuals: Residuals,
        distance: NDArray[np.float64],
        desired: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        advanced = np.empty_like(state)
        for row, index in enumerate(indices):
            advanced[row] = self.step(
                state[row], residuals.normals[row], distance[row], desired[row], self._record(int(index))
            )
        return advanced

    def halted(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Grasps whose last step no backend solved: the loop stops them where they are."""
        return np.array([self._record(int(index)).status != "running" for index in indices], dtype=bool)

    def halt_status(self, index: int) -> str:
        return self._record(index).status

    def details(self, index: int) -> dict[str, Any]:
        """Per-step records of grasp ``index``: binding limits, slack used, solver statistics."""
        record = self._record(index)
        slack_steps = [s for s in record.slack if s]
        details: dict[str, Any] = {
            "stepper": "qp",
            "hand": self.hand.describe(),
            "limits": [repr(limit) for limit in self.limits],
            "solver": self.solver.names,
            "stepper_status": record.status,
            "stopped_at": record.stopped_at,
            "message": record.message,
            "binding": record.binding,
            "slack": record.slack,
            "max_slack": max((max(s.values()) for s in slack_steps), default=0.0),
            "slack_steps": len(slack_steps),
            "backend": record.backend,
            "fell_back": record.fell_back,
            "build_time": record.build_time,
            "solve_time": record.solve_time,
            "check_time": record.check_time,
        }
        if self.record_problems:
            details["problems"] = record.problems
        return details


def refine_hand_batch(
    surface: Surface,
    hand: Hand,
    initial_configuration: ArrayLike,
    law: LawLike = "exact",
    *,
    limits: Sequence[Limit] | None = None,
    solver: Any = None,
    step: float = DEFAULT_STEP,
    max_move: float = DEFAULT_MAX_MOVE,
    tol: float = DEFAULT_TOL,
    max_steps: int = DEFAULT_MAX_STEPS,
    length_scale: float | None = None,
    settings: StepSettings | None = None,
    contact_tolerance: float | None = None,
    record_problems: bool = False,
) -> list[RefineResult]:
    """:func:`refine_hand` for a (B, n) batch of configurations; one result per grasp."""
    from .limits import default_limits

    max_steps = _check_settings(step, max_move, tol, max_steps)
    scale = surface.characteristic_length if length_scale is None else as_positive(length_scale, "length_scale")
    law_instance = get_law(law)
    chosen_limits = default_limits(hand, surface) if limits is None else list(limits)
    stepper = QPStepper(hand, chosen_limits, solver, settings, record_problems)
    state = stepper.initial_state(initial_configuration)
    check_near_surface(
        surface, stepper.fingertips(state), scale, "fingertip",
        "start with the fingertips on or near the object (e.g. TwoFingerGripper.from_contacts)",
        "initial_configuration",
    )
    touch = 0.01 * scale if contact_tolerance is None else as_positive(contact_tolerance, "contact_tolerance")
    results = run_refinement(
        surface, stepper, state, law_instance, step=step, max_move=max_move, tol=tol, max_steps=max_steps,
        length_scale=scale,
    )
    return [_finish(result, stepper, index, surface, touch) for index, result in enumerate(results)]


def _finish(result: RefineResult, stepper: QPStepper, index: int, surface: Surface, touch: float) -> RefineResult:
    """Check that a converged grasp's fingertips really touch the surface."""
    final_config = result.configuration[-1] if result.configuration is not None else None
    if final_config is not None:
        tips = stepper.hand.fingertips(final_config)
        gaps = surface.signed_distance(tips)
        result.details["fingertip_distance"] = gaps
        if result.converged and float(np.max(np.abs(gaps))) > touch:
            # The residuals vanish at the projections, but the fingertips are not touching.
            result.converged = False
            result.status = "off_surface"
    result.details["contact_tolerance"] = touch
    return result


def refine_hand(
    surface: Surface,
    hand: Hand,
    initial_configuration: ArrayLike,
    law: LawLike = "exact",
    *,
    limits: Sequence[Limit] | None = None,
    solver: Any = None,
    step: float = DEFAULT_STEP,
    max_move: float = DEFAULT_MAX_MOVE,
    tol: float = DEFAULT_TOL,
    max_steps: int = DEFAULT_MAX_STEPS,
    length_scale: float | None = None,
    settings: StepSettings | None = None,
    contact_tolerance: float | None = None,
    record_problems: bool = False,
) -> RefineResult:
    """Refine one grasp of a hand: the refinement loop with the step QP as its stepper.

    Args:
        surface: the surface the fingertip centres move on (its fingertip radius should
            be the hand's).
        hand: a :class:`~graspqp.hands.Hand` (``FreeContacts``, ``TwoFingerGripper``...).
        initial_configuration: (n,) the hand's configuration, fingertips on or near the
            surface (farther than 0.1 L is an error).
        law: a law or its name ("exact", "approximate", ...).
        limits: the limits to obey; None for :func:`graspqp.limits.default_limits` of the
            hand and the surface (joint, step, aperture, and collision with the object if
            the hand has a palm or links; pass a list to add a table or drop limits).
        solver: a backend name, a :class:`~graspqp.solvers.QPSolver`, or None.
        step, max_move, tol, max_steps, length_scale: as for :func:`graspqp.refine`.
        settings: the step QP's weights (:class:`StepSettings`).
        contact_tolerance: a converged grasp whose fingertips end farther than this from
            the surface (m; default 0.01 L) is reported as ``"off_surface"``.
        record_problems: keep every step's QPProblem in ``result.details["problems"]``.

    Returns:
        :class:`~graspqp.refine.RefineResult`; ``status`` is "converged", "max_steps",
        "off_surface" (residuals vanish but a limit kept a fingertip off the surface), or
        "solver_failed" (no backend solved a step: the grasp stopped there, see
        ``details["message"]``). ``details`` holds per step the binding limits, the slack
        used on softened rows, and the solver's name and times; ``configuration`` is the
        hand's configuration at every step.

    Raises:
        InvalidInputError: bad shapes or settings, fingertips far from the surface.
        UnknownNameError: an unknown law or solver name.
    """
    config = hand.check_configuration(initial_configuration, "initial_configuration")
    if config.ndim != 1:
        raise InvalidInputError(
            "refine_hand() takes one configuration (n,); use refine_hand_batch() for (B, n)", "initial_configuration"
        )
    return refine_hand_batch(
        surface, hand, config[None, :], law, limits=limits, solver=solver, step=step, max_move=max_move, tol=tol,
        max_steps=max_steps, length_scale=length_scale, settings=settings, contact_tolerance=contact_tolerance,
        record_problems=record_problems,
    )[0]
