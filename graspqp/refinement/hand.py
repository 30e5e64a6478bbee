"""The QP stepper: a hand (or free contacts under limits) moved by the step QP of :mod:`graspqp.step`."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_positive
from ..errors import InvalidInputError, NoSolutionFound
from ..hands.base import Hand
from ..limits.base import Limit
from ..optim import QPProblem
from ..residuals import Residuals
from ..step import StepOutcome, StepSettings, check_limits, take_step
from ..surfaces.base import Surface
from .loop import CONTACT_TOLERANCE, Stepper
from .result import RefineResult, StepRecords

__all__ = ["CONTACT_TOLERANCE", "QPStepper"]

Array = NDArray[np.float64]


class _GraspLog:
    """One grasp's steps as :class:`QPStepper` takes them (lists, appended per step)."""

    __slots__ = ("binding", "slack", "backend", "fell_back", "build_time", "solve_time", "check_time", "problems",
                 "status", "stopped_at", "message")

    def __init__(self) -> None:
        self.binding: list[tuple[str, ...]] = []
        self.slack: list[dict[str, float]] = []
        self.backend: list[str] = []
        self.fell_back: list[bool] = []
        self.build_time: list[float] = []
        self.solve_time: list[float] = []
        self.check_time: list[float] = []
        self.problems: list[QPProblem] = []
        self.status = "running"
        self.stopped_at: int | None = None
        self.message = ""

    def append(self, outcome: StepOutcome, keep_problem: bool) -> None:
        self.binding.append(outcome.binding)
        self.slack.append(outcome.slack)
        self.backend.append(outcome.backend)
        self.fell_back.append(bool(outcome.fell_back))
        self.build_time.append(outcome.build_time)
        self.solve_time.append(outcome.solve_time)
        self.check_time.append(outcome.check_time)
        if keep_problem:
            self.problems.append(outcome.problem)


class QPStepper(Stepper):
    """A :class:`~graspqp.refinement.Stepper` that moves a hand by the step QP.

    Each grasp's step is built and solved (:func:`graspqp.step.take_step`) with one
    :class:`~graspqp.solvers.QPSolver` kept for the whole run. A step whose QP no backend
    solves (:class:`~graspqp.errors.NoSolutionFound`) stops that grasp where it is, with
    status ``"solver_failed"`` and the solver's message; nothing unchecked is ever applied.
    Each result gets its :class:`~graspqp.refinement.StepRecords`, and a converged grasp whose
    fingertips do not touch the surface is reported ``"off_surface"``.

    Args:
        hand: the hand.
        limits: its limits.
        solver: a backend name, a QPSolver, or None (default backend with fallbacks).
        settings: :class:`~graspqp.step.StepSettings`.
        record_problems: keep every step's QPProblem in ``step_records.problems`` (for benchmarks).
        contact_tolerance: metres (default :data:`CONTACT_TOLERANCE` · L).

    Raises:
        InvalidInputError: ``hand`` not a Hand, a limit not a Limit, a non-positive tolerance.
        UnknownNameError: an unknown solver name.
    """

    def __init__(
        self,
        hand: Hand,
        limits: Sequence[Limit] = (),
        solver: Any = None,
        settings: StepSettings | None = None,
        record_problems: bool = False,
        contact_tolerance: float | None = None,
    ) -> None:
        from ..solvers import QPSolver, make_solver

        if not isinstance(hand, Hand):
            raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
        self.hand = hand
        self.limits = check_limits(limits)
        self.contact_count = hand.contact_count
        self.settings = settings or StepSettings()
        self.solver = solver if isinstance(solver, QPSolver) else make_solver(solver)
        self.solver.prefer_compiled()  # a run is many small re-checks (the same test, compiled)
        self.record_problems = record_problems
        self.contact_tolerance = (
            None if contact_tolerance is None else as_positive(contact_tolerance, "contact_tolerance")
        )
        self._logs: dict[int, _GraspLog] = {}

    def initial_state(self, initial: ArrayLike) -> NDArray[np.float64]:
        """(B, n) configurations from one (n,) configuration or a (B, n) batch."""
        state = self.hand.check_configuration(initial, "initial_configuration")
        return np.atleast_2d(state).copy()

    def fingertips(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.hand.fingertips(state)

    def _log(self, index: int) -> _GraspLog:
        log = self._logs.get(index)
        if log is None:
            log = self._logs[index] = _GraspLog()
        return log

    def _step(self, q: Array, normals: Array, distance: Array, desired: Array, log: _GraspLog) -> Array:
        """The next configuration of one grasp (q itself once the grasp has stopped)."""
        if log.status != "running":
            return q
        try:
            outcome = take_step(self.hand, q, normals, distance, desired, self.limits, self.settings, self.solver)
        except NoSolutionFound as error:
            log.status = "solver_failed"
            log.stopped_at = len(log.binding)
            log.message = str(error)
            return q
        log.append(outcome, self.record_problems)
        # q is the loop's own state and dq a re-checked (finite) step: no need to validate.
        return self.hand.integrate_unchecked(q, outcome.dq)

    def advance(self, state: Array, indices: NDArray[np.int64], residuals: Residuals, distance: Array,
                desired: Array) -> Array:
        """Each active grasp's step QP, solved and applied (see :meth:`Stepper.advance`)."""
        advanced = np.empty_like(state)
        for row, index in enumerate(indices):
            advanced[row] = self._step(
                state[row], residuals.normals[row], distance[row], desired[row], self._log(int(index))
            )
        return advanced

    def halted(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Grasps whose last step no backend solved: the loop stops them where they are."""
        return np.array([self._log(int(index)).status != "running" for index in indices], dtype=bool)

    def halt_status(self, index: int) -> str:
        return self._log(index).status

    def contact_tolerance_for(self, length_scale: float) -> float:
        return CONTACT_TOLERANCE * length_scale if self.contact_tolerance is None else self.contact_tolerance

    def relaxing(self, indices: NDArray[np.int64], above: float = 0.0) -> NDArray[np.bool_]:
        return np.array([any(amount > above for amount in (self._log(int(i)).slack or [{}])[-1].values())
                         for i in indices], dtype=bool)

    def binding(self, index: int) -> tuple[tuple[str, ...], ...]:
        return tuple(self._log(index).binding)

    def finish(self, index: int, result: RefineResult, surface: Surface) -> RefineResult:
        """Attach grasp ``index``'s :class:`StepRecords`; a converged grasp whose fingertips end
        farther than the contact tolerance from ``surface`` becomes ``"off_surface"``."""
        touch = self.contact_tolerance_for(result.length_scale)
        gaps = surface.signed_distance(self.hand.fingertips(result.configuration[-1]))
        if result.converged and float(np.max(np.abs(gaps))) > touch:
            # The residuals vanish at the projections, but the fingertips are not touching.
            result.converged = False
            result.status = "off_surface"
        result.step_records = self._records(self._log(index), result.steps, gaps, touch)
        return result

    def _records(self, log: _GraspLog, steps: int, gaps: Array, touch: float) -> StepRecords:
        # The loop also advances a grasp in the iteration it converges at while others of its
        # batch go on; that move is discarded, so only the first ``steps`` entries are steps taken.
        return StepRecords(
            hand=self.hand.describe(),
            limits=tuple(repr(limit) for limit in self.limits),
            solver_chain=tuple(self.solver.names),
            stepper_status=log.status,
            stopped_at=log.stopped_at,
            message=log.message,
            binding=tuple(log.binding[:steps]),
            slack=tuple(log.slack[:steps]),
            backend=tuple(log.backend[:steps]),
            fell_back=np.array(log.fell_back[:steps], dtype=bool),
            build_time=np.array(log.build_time[:steps], dtype=np.float64),
            solve_time=np.array(log.solve_time[:steps], dtype=np.float64),
            check_time=np.array(log.check_time[:steps], dtype=np.float64),
            problems=tuple(log.problems[:steps]),
            fingertip_distance=gaps,
            contact_tolerance=float(touch),
        )
