"""Speed of the gripper's step QP: per backend on recorded towel-roll steps, and the whole step (``benchmarks/perf_step.py``).

1. Per backend, on the step problems recorded by ``benchmarks/towel_roll.py``
   (``benchmarks/data/step_problems.npz``, taken in order as one trajectory):
   :func:`~graspqp.bench.measure_backend` rows, with baselines (a cvxpy problem rebuilt from
   constants every step, CLARABEL and OSQP) and references (daqp polished on its active set).
2. The whole gripper step as the refinement loop runs it for one grasp
   (:class:`OneGraspStep`): fingertips → surface query → residuals → approximate null-space
   law → build → solve (default backend, checked) → integrate; per part and whole.
"""

from __future__ import annotations

import statistics
from typing import Any, Callable, Sequence

import numpy as np

from .._validate import as_count, as_sequence_of
from ..errors import InvalidInputError
from ..laws import get_law
from ..optim import QPProblem
from ..refinement import QPStepper, refine_batch, towel_roll_starts
from ..residuals import residuals_from_surface
from ..solvers import available_solvers, make_solver
from ..step import build_step_unchecked, solve_step, take_step
from .arguments import MAX_PROBLEMS, as_hand, as_surface, as_problems, as_progress, as_repeats, as_seed, as_steps, as_trials
from .qp_measure import measure_backend
from .references import polish
from .scenes import limit_sets, penetration_watcher, towel_roll_surface
from .timing import median_time

__all__ = ["OneGraspStep", "backend_table", "daqp_references", "towel_roll_configurations", "whole_step_timings"]


def daqp_references(problems: Sequence[QPProblem]) -> list[np.ndarray]:
    """daqp's answer to each problem, polished on its active set where that works.

    Raises:
        InvalidInputError: not a list of QPProblem.
    """
    problems = as_problems(problems)
    solver = make_solver("daqp", fallback=False)
    out = []
    for problem in problems:
        x = solver.solve(problem).x
        polished = polish(problem, x)
        out.append(x if polished is None else polished)
    return out


def backend_table(problems: Sequence[QPProblem], refs: Sequence[np.ndarray], repeats_fast: int, repeats_slow: int,
                  progress: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """Every installed backend and the rebuilt-cvxpy baselines on ``problems`` (trajectory rows as dicts).

    Raises:
        InvalidInputError: not a list of QPProblem with one reference vector each, repeats not within
            [1, MAX_REPEATS], a progress that is not callable.
    """
    problems = as_problems(problems)
    refs = as_sequence_of(refs, np.ndarray, "refs")
    if len(refs) != len(problems):
        raise InvalidInputError(f"refs must give one reference per problem ({len(problems)}), got {len(refs)}", "refs")
    repeats_fast, repeats_slow = as_repeats(repeats_fast, "repeats_fast"), as_repeats(repeats_slow, "repeats_slow")
    as_progress(progress)
    from ..solvers.qp.cvxpy import CvxpyQPBackend

    rows = []
    candidates: list[tuple[str, Any]] = [(name, name) for name in available_solvers()]
    candidates += [("cvxpy rebuilt per step (CLARABEL)", lambda: CvxpyQPBackend("CLARABEL", rebuild=True)),
                   ("cvxpy rebuilt per step (OSQP)", lambda: CvxpyQPBackend("OSQP", rebuild=True))]
    for label, backend in candidates:
        slow = label.startswith(("qpsolvers:", "cvxpy"))
        stats = measure_backend(backend, problems, repeats=repeats_slow if slow else repeats_fast, references=refs)
        entry = stats.to_dict()
        entry["backend"] = label
        rows.append(entry)
        if progress is not None:
            progress(f"  {label:36s} build+solve {entry['build_solve_median'] * 1e6:9.1f} µs  checked "
                     f"{entry['checked_median'] * 1e6:9.1f} µs  passed {entry['passed']}/{entry['problems']}")
    return rows


class OneGraspStep:
    """The refinement loop's work for one grasp and one step, split into timed parts."""

    def __init__(self, surface: Any, gripper: Any, limits: Sequence[Any]) -> None:
        self.surface, self.gripper = surface, gripper
        self.stepper = QPStepper(gripper, limits)
        as_surface(surface).prefer_compiled()  # as the refinement loop does for a hand
        self.law = get_law("approximate")
        self.scale = surface.characteristic_length

    def sense(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fingertips → surface query → residuals → law → the capped desired displacement."""
        tips = self.gripper.fingertips(q[None])
        query = self.surface.query(tips.reshape(-1, 3))
        residuals = residuals_from_surface(query, 1, self.scale)
        desired = 0.05 * self.scale * self.law.displacement(residuals)
        # Row-wise ‖Δx‖ as the loop computes it (three products, no np.linalg call).
        lengths = np.sqrt(desired[..., 0] ** 2 + desired[..., 1] ** 2 + desired[..., 2] ** 2)
        desired *= np.minimum(1.0, 0.05 * self.scale / np.maximum(lengths, 1e-300))[..., None]
        return residuals.normals[0], query.distance, desired[0]

    def build(self, q: np.ndarray, sensed: tuple[np.ndarray, np.ndarray, np.ndarray]) -> Any:
        """The step QP (Jacobian, limits with collision distances, the QPProblem), as the stepper builds it
        (rows that cannot bind left out, checked by ``solve_step``)."""
        normals, distance, desired = sensed
        return build_step_unchecked(self.gripper, q, normals, distance, desired, self.stepper.limits,
                                    self.stepper.settings, prune=True)

    def whole(self, q: np.ndarray) -> np.ndarray:
        """One whole step: sense, build, solve (checked), integrate."""
        normals, distance, desired = self.sense(q)
        stepper = self.stepper
        outcome = take_step(stepper.hand, q, normals, distance, desired, stepper.limits, stepper.settings,
                            stepper.solver)
        return stepper.hand.integrate_unchecked(q, outcome.dq)


def whole_step_timings(surface: Any, gripper: Any, limits: Sequence[Any], configurations: Sequence[np.ndarray],
                       repeats: int) -> dict[str, float]:
    """Median seconds over ``configurations`` of each part of one step and of the whole step.

    Raises:
        InvalidInputError: not a Surface and a hand, limits not a list, configurations not (B, n) finite
            configurations of the hand, ``repeats`` not within [1, MAX_REPEATS] (all before any step is timed).
    """
    as_surface(surface)
    as_hand(gripper)
    if not isinstance(limits, (list, tuple)):
        raise InvalidInputError(f"limits must be a list of Limit instances, got {type(limits).__name__}", "limits")
    configurations = np.atleast_2d(gripper.check_configuration(configurations, "configurations"))
    repeats = as_repeats(repeats)
    runner = OneGraspStep(surface, gripper, limits)
    parts: dict[str, list[float]] = {"sense": [], "build": [], "solve": [], "integrate": [], "whole": []}
    solver = runner.stepper.solver
    for q in configurations:
        sensed = runner.sense(q)
        problem, metadata = runner.build(q, sensed)
        outcome = solve_step(problem, metadata, solver)
        parts["sense"].append(median_time(lambda: runner.sense(q), repeats))
        parts["build"].append(median_time(lambda: runner.build(q, sensed), repeats))
        # A fresh problem per solve, as in the loop: the re-check caches per-problem scales
        # and labels, so re-solving one problem object would time less than a step pays.
        fresh = iter([runner.build(q, sensed) for _ in range(repeats)])
        parts["solve"].append(median_time(lambda: solve_step(*next(fresh), solver), repeats))
        # What the stepper calls: its state and the re-checked step need no validation.
        parts["integrate"].append(median_time(lambda: gripper.integrate_unchecked(q, outcome.dq), repeats))
        parts["whole"].append(median_time(lambda: runner.whole(q), repeats))
    return {name: statistics.median(values) for name, values in parts.items()}


def towel_roll_configurations(count: int, seed: int = 2010, *, hand: Any = None, trajectories: int = 12,
                              max_steps: int = 1500) -> tuple[Any, Any, dict[str, list], np.ndarray]:
    """(roll, hand, limit sets, ``count`` configurations) drawn from ``trajectories`` towel-roll trajectories
    with collision limits (``hand``: default the gripper).

    Raises:
        InvalidInputError: count not within [1, MAX_PROBLEMS], a bad seed, a hand that is not one,
            trajectories not within [1, MAX_TRIALS], max_steps not within [0, MAX_STEPS].
    """
    count = as_count(count, "count", low=1, high=MAX_PROBLEMS)
    seed = as_seed(seed)
    if hand is not None:
        as_hand(hand, "hand")
    trajectories, max_steps = as_trials(trajectories, "trajectories", low=1), as_steps(max_steps)
    from ..hands import TwoFingerGripper
    from ..limits import ObjectObstacle

    gripper = TwoFingerGripper() if hand is None else hand
    surface = towel_roll_surface(gripper)
    obstacle = ObjectObstacle(surface)
    starts, _ = towel_roll_starts(gripper, surface, penetration_watcher(obstacle), trajectories, seed)
    sets = limit_sets(gripper, surface, obstacle)
    results = refine_batch(surface, starts, "approximate", hand=gripper, restarts=0, limits=sets["with_limits"],
                           max_steps=max_steps, closure=None)
    configurations = np.concatenate([r.configuration[:-1] for r in results])
    rng = np.random.default_rng(0)
    chosen = configurations[np.sort(rng.choice(len(configurations), size=min(count, len(configurations)),
                                               replace=False))]
    return surface, gripper, sets, chosen
