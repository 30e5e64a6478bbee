"""Solving the step QP and reading the answer back: the step, its binding limits, its slack.

:func:`solve_step` solves a built step (relaxing violated rows first, :mod:`graspqp.step.relax`)
with any backend chain of :mod:`graspqp.solvers`; every answer is graspqp-re-checked before it
is accepted. :func:`take_step` is one whole controller step of one grasp: build (timed) and solve.
"""

from __future__ import annotations

from dataclasses import dataclass
from time import perf_counter
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import as_instance
from ..errors import InvalidInputError
from ..hands.base import Hand
from ..limits.base import Limit
from ..optim import QPProblem
from .build import StepMetadata, build_step_unchecked
from .relax import build_relaxation, relaxed_step
from .settings import StepSettings

__all__ = ["StepOutcome", "binding_labels", "solve_step", "take_step"]

Array = NDArray[np.float64]


@dataclass
class StepOutcome:
    """One solved step.

    Attributes:
        dq: (n,) the step, checked by graspqp's re-check.
        binding: labels of the limits binding at the solution (rows and box sides), each once.
        slack: {label: s*} of the relaxed rows: how far each violated row had to give.
        backend, status: the solver backend whose answer was accepted, and its status.
        build_time: seconds to build the QP (limits included; 0 unless :func:`take_step` built it),
            solve_time: the backend's build+solve seconds (both phases), check_time: graspqp's
            re-check, fell_back: an earlier backend's answer was rejected.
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


def _box_label(metadata: StepMetadata, name: str) -> str | None:
    """The limit label of a QP bound name "lb[j]"/"ub[j]" (None for slack bounds)."""
    side, index = name[:2], int(name[3:-1])
    if index >= metadata.n:
        return None
    labels = metadata.box.lower_labels if side == "lb" else metadata.box.upper_labels
    return labels[index] or name


def binding_labels(metadata: StepMetadata, active: Sequence[str]) -> tuple[str, ...]:
    """The limit labels behind a solution's active set, in order, each once.

    Row names are the limits' row labels already; a bound "lb[j]"/"ub[j]" becomes the label
    of the limit that set that side of the box (its own name if none did), and bounds on
    slack variables are left out.

    Raises:
        InvalidInputError: ``metadata`` not a StepMetadata, ``active`` not a list of names.
    """
    as_instance(metadata, StepMetadata, "metadata")
    if isinstance(active, (str, bytes)) or not isinstance(active, (list, tuple)) or \
            not all(isinstance(name, str) for name in active):
        raise InvalidInputError(f"active must be a list of row names, got {active!r}", "active")
    return _binding_labels(metadata, active)


def _binding_labels(metadata: StepMetadata, active: Sequence[str]) -> tuple[str, ...]:
    """:func:`binding_labels` of a solution graspqp made (the step's own path: nothing to check)."""
    binding: list[str] = []
    for name in active:
        if name.startswith(("lb[", "ub[")):
            label = _box_label(metadata, name)
            if label is not None:
                binding.append(label)
        else:
            binding.append(name)
    return tuple(dict.fromkeys(binding))


def _binding_of(metadata: StepMetadata, check: Any) -> tuple[str, ...]:
    """:func:`binding_labels` of a checked solution's active set, read off its slacks in one pass
    (the same labels in the same order as through ``check.active``'s row names, without them).

    A G row binds when its upper slack is ≤ tol.active · s; a box side j < n when its slack is
    (its lower side only if the upper does not bind), in the order G rows, lower sides, upper sides.
    """
    if check.slack_up is None:
        return ()
    problem = check.problem
    st = problem.stacked
    threshold = check.tolerance.active * problem.rhs_scale
    up, lo = check.slack_up.tolist(), check.slack_lo.tolist()
    box, labels = st.n_box, problem.labels
    binding = [labels[i] for i in range(st.n_ineq) if up[box + i] <= threshold]
    sides = min(box, metadata.n)
    lower, upper = metadata.box.lower_labels, metadata.box.upper_labels
    binding += [lower[j] or f"lb[{j}]" for j in range(sides) if lo[j] <= threshold and not up[j] <= threshold]
    binding += [upper[j] or f"ub[{j}]" for j in range(sides) if up[j] <= threshold]
    return tuple(dict.fromkeys(binding))


def solve_step(problem: QPProblem, metadata: StepMetadata, solver: Any = None) -> StepOutcome:
    """Solve a step QP with :func:`graspqp.solvers.solve_qp` and read it back.

    Violated rows (``metadata.soft_rows``) are relaxed first: phase 1 finds their smallest
    violations s*, phase 2 solves the step with them moved out by s* (:mod:`graspqp.step.relax`).
    A problem built with rows left out (``metadata.pruning``) has its solutions checked, and
    the full problem (``metadata.rebuild()``, its seconds in ``build_time``) is solved instead
    when a left-out row might bind (:mod:`graspqp.limits.row_pruning`).

    Args:
        solver: a backend name, a :class:`~graspqp.solvers.QPSolver` (keep one for a
            trajectory: workspaces are reused), or None for the default with fallbacks.

    Raises:
        NoSolutionFound: no backend's answer passed the re-check.
        InvalidInputError: ``problem`` is not a QPProblem or ``metadata`` not a StepMetadata.
    """
    from ..solvers import solve_qp

    as_instance(problem, QPProblem, "problem")
    as_instance(metadata, StepMetadata, "metadata")

    slack: dict[str, float] = {}
    relaxation_time = 0.0
    steps = []  # what the pruning checks must hold at: phase 1's step (if any) and the solution
    if metadata.soft_rows:
        relaxation, mapping = build_relaxation(problem, metadata)
        first = solve_qp(relaxation, solver)
        steps.append(first.x[: metadata.n])
        amounts = mapping.slacks(first.x)
        relaxation_time = first.build_time + first.solve_time
        problem = relaxed_step(problem, metadata, amounts)
        slack = {label: float(a) for label, a in zip(mapping.labels, amounts) if a > 1e-12}
    solution = solve_qp(problem, solver)
    if metadata.pruning and metadata.rebuild is not None:
        steps.append(solution.x[: metadata.n])
        if not all(check.holds(dq) for check in metadata.pruning for dq in steps):
            # A left-out row might bind: solve the full problem (graspqp.limits.row_pruning).
            started = perf_counter()
            full_problem, full_metadata = metadata.rebuild()
            rebuilt = perf_counter() - started
            outcome = solve_step(full_problem, full_metadata, solver)
            outcome.build_time += rebuilt
            return outcome
    return StepOutcome(
        dq=np.array(solution.x[: metadata.n], dtype=np.float64),
        binding=_binding_of(metadata, solution.check),
        slack=slack,
        backend=solution.backend,
        status=solution.status,
        build_time=0.0,
        solve_time=solution.build_time + solution.solve_time + relaxation_time,
        check_time=solution.check_time,
        fell_back=solution.fell_back,
        problem=problem,
    )


def take_step(hand: Hand, q: Array, normals: Array, distance: Array, desired: Array, limits: Sequence[Limit],
              settings: StepSettings, solver: Any) -> StepOutcome:
    """One controller step of one grasp: build the step QP (timed) and solve it.

    Takes validated arrays, as :func:`~graspqp.step.build_step_unchecked` does; the outcome's
    ``build_time`` is the build's seconds. The caller applies the step with
    ``hand.integrate_unchecked(q, outcome.dq)``.

    Raises:
        NoSolutionFound: no backend's answer passed the re-check.
        InvalidInputError: ``hand`` not a Hand or ``settings`` not StepSettings (the arrays are
            the caller's to validate: this is the stepper's fast path).
    """
    as_instance(hand, Hand, "hand")
    as_instance(settings, StepSettings, "settings")
    started = perf_counter()
    problem, metadata = build_step_unchecked(hand, q, normals, distance, desired, limits, settings, prune=True)
    built = perf_counter() - started
    outcome = solve_step(problem, metadata, solver)
    outcome.build_time += built
    return outcome
