"""What a refinement returns: :class:`RefineResult`, and :class:`StepRecords` for runs whose steps were QPs."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..optim import QPProblem
from .outcomes import Grasp, Outcome

__all__ = ["RefineResult", "StepRecords"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class StepRecords:
    """Per-step records of a run whose every step was a QP (a hand, or free contacts under limits).

    Every per-step field has one entry per step taken (``RefineResult.steps``), in order;
    entry i describes the move from configuration i to configuration i + 1.

    Attributes:
        hand: the hand's one-line description (:meth:`~graspqp.hands.Hand.describe`).
        limits: repr of each limit obeyed, in order.
        solver_chain: the QP backends in the order they are tried.
        stepper_status: "running" (every step was solved) or "solver_failed" (no backend
            solved the step after the last one; the run stopped there).
        stopped_at: the step that no backend solved (= ``steps``), None when none failed.
        message: the solver failure's message ("" when none failed).
        binding: (steps,) per step, the labels of the limits binding at its solution.
        slack: (steps,) per step, {row label: s*} of the rows violated at its start and
            relaxed by s* (metres, or the row's units); {} for a step that relaxed nothing.
        backend: (steps,) per step, the backend whose answer was accepted.
        fell_back: (steps,) bool, per step, whether an earlier backend's answer was rejected.
        build_time: (steps,) seconds building each step QP (limits included).
        solve_time: (steps,) the backend's build+solve seconds per step (both relaxation phases).
        check_time: (steps,) seconds of graspqp's re-check per step.
        problems: (steps,) each step's solved QPProblem with ``record_problems=True``, else ().
        fingertip_distance: (k,) signed distance of each final fingertip centre from the
            surface, metres.
        contact_tolerance: a converged run whose fingertips end farther than this (metres)
            from the surface is reported "off_surface".
    """

    hand: str
    limits: tuple[str, ...]
    solver_chain: tuple[str, ...]
    stepper_status: str
    stopped_at: int | None
    message: str
    binding: tuple[tuple[str, ...], ...]
    slack: tuple[dict[str, float], ...]
    backend: tuple[str, ...]
    fell_back: NDArray[np.bool_]
    build_time: Array
    solve_time: Array
    check_time: Array
    problems: tuple[QPProblem, ...]
    fingertip_distance: Array
    contact_tolerance: float

    @property
    def solves(self) -> int:
        """Step QPs solved (= steps taken)."""
        return len(self.backend)

    @property
    def fallbacks(self) -> int:
        """Steps at which an earlier backend's answer was rejected and the next one tried."""
        return int(np.count_nonzero(self.fell_back))

    @property
    def slack_steps(self) -> int:
        """Steps that relaxed a violated row."""
        return sum(1 for relaxed in self.slack if relaxed)

    @property
    def max_slack(self) -> float:
        """The largest s* of any relaxed row over the run (0.0 when none was relaxed)."""
        return max((max(relaxed.values()) for relaxed in self.slack if relaxed), default=0.0)

    @property
    def relaxed_rows(self) -> tuple[str, ...]:
        """Sorted labels of the rows relaxed (s* > 0) at some step: limits already crossed."""
        return tuple(sorted({label for relaxed in self.slack for label, amount in relaxed.items() if amount > 0}))

    @property
    def binding_counts(self) -> dict[str, int]:
        """{label: number of steps at which it was binding}, in order of first binding."""
        counts: dict[str, int] = {}
        for labels in self.binding:
            for label in labels:
                counts[label] = counts.get(label, 0) + 1
        return counts


@dataclass
class RefineResult:
    """The outcome of refining one grasp.

    ``points``, ``contacts``, ``normals``, ``force``, ``moment`` and ``history`` describe the
    *last* iterate (as ``final``); ``closure`` and ``quality`` are the verdict on the *best
    feasible* grasp visited (``best``: lowest Φ = max(‖f‖, ‖m‖/L) with every fingertip within
    the contact tolerance), the grasp one would execute. For a converged trial the two are the
    same iterate. No feasible grasp visited: ``best`` is None and so are ``closure`` and
    ``quality`` ("not in contact", never a force-closure verdict).

    Attributes:
        converged: ``status == "converged"``.
        status: one of :data:`~graspqp.refinement.outcomes.STATUSES` ("converged", "stalled",
            "held_by_limit", "oscillating", "diverging", "max_steps", "solver_failed",
            "off_surface"; see :mod:`graspqp.refinement.outcomes`).
        points: (k, 3) final fingertip centres (on the surface the centres move on).
        contacts: (k, 3) final physical contact points on the object.
        normals: (k, 3) final outward normals.
        steps: iterations taken (accepted and rejected trials, one per escape move).
        history: (steps + 1, 2) per iteration (‖f‖, ‖m‖/L), row 0 the initial grasp.
        trajectory: (steps + 1, k, 3) fingertip centres at every iteration.
        law: the law's repr.
        length_scale: L used for the moment error, metres.
        force: (3,) final f; moment: (3,) final m (metres).
        configuration: (steps + 1, n) the stepper's configuration (hand joints) per iteration.
        closure, quality: ``best``'s :class:`~graspqp.closure.ForceClosureResult` and
            :class:`~graspqp.closure.QualityResult` (None with ``closure=None`` or no ``best``).
        step_records: :class:`StepRecords` when every step was a QP (a hand, limits or a
            solver given); None for free-floating contacts.
        final: the last iterate as a :class:`~graspqp.refinement.outcomes.Grasp` (its own
            closure verdict only when it is in contact).
        best: the best feasible grasp visited, with its ``step`` (None if none was feasible).
        outcome: :class:`~graspqp.refinement.outcomes.Outcome`: step rule, accepted steps,
            escapes, the limits a ``held_by_limit`` trial was held by, crease contacts.
    """

    converged: bool
    status: str
    points: Array
    contacts: Array
    normals: Array
    steps: int
    history: Array
    trajectory: Array
    law: str
    length_scale: float
    force: Array
    moment: Array
    configuration: Array | None = None
    closure: Any = None
    quality: Any = None
    step_records: StepRecords | None = None
    final: Grasp | None = None
    best: Grasp | None = None
    outcome: Outcome = field(default_factory=Outcome)

    @property
    def in_contact(self) -> bool:
        """Every fingertip of the last iterate within the contact tolerance of the surface."""
        return True if self.final is None else self.final.in_contact

    @property
    def force_error(self) -> float:
        """Final ‖f‖."""
        return float(self.history[-1, 0])

    @property
    def moment_error(self) -> float:
        """Final ‖m‖ / L."""
        return float(self.history[-1, 1])
