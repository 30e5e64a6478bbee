"""Running the gripper experiments and summarizing them: convergence, penetrations, angles, residuals.

:func:`run_gripper_experiment` runs both limit sets of :func:`~graspqp.bench.limit_sets` from the
same starts and summarizes each run (:func:`summarize_gripper_run`): trials converged
(‖f‖ ≤ 1e-4 and ‖m‖/L ≤ 1e-4 within the step budget, the fingertips touching), penetrations
(trials in which the palm or a finger link ever came closer than 0 to the object, or any
hand body to the table, along the whole trajectory, distances exact), min_clearance, the
final angle between the fingertip line and the roll's axis (Fig. 7) and the residuals
averaged over the trials that end near π/2 (Fig. 8) or at low error (Figs. 9, 10).
"""

from __future__ import annotations

import time
from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import MAX_STEPS, as_count, as_float_array, as_instance, as_positive, as_vector, check_finite
from ..errors import InvalidInputError
from ..limits import CollisionLimit
from ..optim import QPProblem
from .arguments import MAX_PROBLEMS, as_hand, as_names, as_results
from .clearance import clearance_trace, fingertip_angle
from .closure_fractions import closure_fractions
from .scenes import GRIPPER_LAW, limit_sets, penetration_watcher

__all__ = ["NEAR_HALF_PI", "padded_histories", "run_gripper_experiment", "summarize_gripper_run",
           "towel_roll_step_problems"]

Array = NDArray[np.float64]
#: Trials ending within this of π/2 form the Fig. 8 average (rad).
NEAR_HALF_PI = 0.25


def padded_histories(histories: Sequence[Array], length: int) -> Array:
    """(trials, length, 2) histories, each held at its final value after it stopped.

    Raises:
        InvalidInputError: ``histories`` not a list of finite (T ≥ 1, 2) arrays, ``length`` not within [1, MAX_STEPS + 1].
    """
    if not isinstance(histories, (list, tuple)):
        raise InvalidInputError(f"histories must be a list of (T, 2) arrays, got {type(histories).__name__}", "histories")
    length = as_count(length, "length", low=1, high=MAX_STEPS + 1)
    histories = [as_float_array(history, "histories") for history in histories]
    for history in histories:
        if history.ndim != 2 or history.shape[1] != 2 or not len(history):
            raise InvalidInputError(f"histories must be (T >= 1, 2) arrays, got shape {history.shape}", "histories")
        check_finite(history, "histories")
    out = np.empty((len(histories), length, 2))
    for i, history in enumerate(histories):
        n = min(len(history), length)
        out[i, :n] = history[:n]
        out[i, n:] = history[n - 1]
    return out


def _clearance_fields(object_min: Array, table_min: Array) -> dict[str, Any]:
    return {
        "min_clearance": float(min(object_min.min(), table_min.min())),
        "penetrations_object": int((object_min < 0).sum()),
        "penetrations_table": int((table_min < 0).sum()),
        "min_clearance_object": float(object_min.min()),
        "min_clearance_table": float(table_min.min()),
        "deepest_penetration": float(min(0.0, object_min.min(), table_min.min())),
    }


def _step_fields(results: Sequence[Any]) -> dict[str, Any]:
    """Statuses, step counts, slack and binding limits of the run's trials."""
    converged = np.array([r.converged for r in results])
    steps = np.array([r.steps for r in results])
    slack_steps = np.array([r.step_records.slack_steps for r in results])
    binding_collision = np.array(
        [sum(any(label.startswith("collision") for label in labels) for labels in r.step_records.binding)
         for r in results]
    )
    statuses: dict[str, int] = {}
    for r in results:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    low_error = [r.history[-1, 0] <= 1e-2 and r.history[-1, 1] <= 1e-2 for r in results]
    return {
        "statuses": statuses,
        "steps_median_converged": float(np.median(steps[converged])) if converged.any() else None,
        "steps_max": int(steps.max()),
        "trials_with_slack": int((slack_steps > 0).sum()),
        "max_slack": float(max(r.step_records.max_slack for r in results)),
        "trials_with_slack_over_0.1mm": int(sum(r.step_records.max_slack > 1e-4 for r in results)),
        "low_error": int(np.array(low_error).sum()),
        # Trials that did not converge with a limit (collision or joint) binding in their last 50 steps.
        "unconverged_held_by_a_limit": int(sum(
            (not r.converged) and any(labels for labels in r.step_records.binding[-50:]) for r in results)),
        "trials_with_collision_binding": int((binding_collision > 0).sum()),
        "collision_binding_steps_median": float(np.median(binding_collision)),
    }


def _angle_fields(results: Sequence[Any], traces: Sequence[dict[str, Any]], final_angles: Array,
                  initial_angles: Sequence[float], selected: NDArray[np.bool_]) -> dict[str, Any]:
    """Final angles, the angles where the paper's operator would have stopped each trial
    (its first penetrating step), and their histograms."""
    stopped_angles = []
    for r, t in zip(results, traces):
        below = np.flatnonzero((t["object"] < 0) | (t["table"] < 0))
        stopped_angles.append(fingertip_angle(r.trajectory[below[0]]) if below.size else fingertip_angle(r.points))
    return {
        "final_angle": final_angles.tolist(),
        "angle_if_stopped_at_first_penetration": stopped_angles,
        "angle_if_stopped_histogram": np.histogram(stopped_angles, bins=10, range=(0, np.pi / 2))[0].tolist(),
        "initial_angle": list(map(float, initial_angles)),
        "final_angle_within_0.25_of_half_pi": int(selected.sum()),
        "final_angle_histogram": np.histogram(final_angles, bins=10, range=(0, np.pi / 2))[0].tolist(),
        "initial_angle_histogram": np.histogram(initial_angles, bins=10, range=(0, np.pi / 2))[0].tolist(),
    }


def _by_kind(kinds: Sequence[str], converged: NDArray[np.bool_], penetrating: NDArray[np.bool_],
             final_angles: Array) -> dict[str, Any]:
    by_kind = {}
    for kind in sorted(set(kinds)):
        mask = np.array([k == kind for k in kinds])
        by_kind[kind] = {
            "trials": int(mask.sum()),
            "converged": int(converged[mask].sum()),
            "penetrations": int(penetrating[mask].sum()),
            "final_angle_median": float(np.median(final_angles[mask])),
        }
    return by_kind


def _curve_fields(results: Sequence[Any], selected: NDArray[np.bool_]) -> dict[str, Any]:
    """Residual curves averaged over the selected trials (squared), all trials, the low-error ones."""
    length = int(max(r.steps for r in results)) + 1
    curves = padded_histories([r.history for r in results], length)
    low_error = np.array([r.history[-1, 0] <= 1e-2 and r.history[-1, 1] <= 1e-2 for r in results])
    mean_sq = np.mean(curves[selected] ** 2, axis=0) if selected.any() else np.full((length, 2), np.nan)
    low = (lambda column: curves[low_error, :, column].mean(axis=0)) if low_error.any() else (
        lambda column: np.full(length, np.nan))
    return {
        "mean_squared_residuals": {"trials_averaged": int(selected.sum()), "force_sq": mean_sq[:, 0].tolist(),
                                   "moment_sq": mean_sq[:, 1].tolist()},
        "mean_residuals": {"trials_averaged": len(results), "force": curves[:, :, 0].mean(axis=0).tolist(),
                           "moment": curves[:, :, 1].mean(axis=0).tolist()},
        "mean_residuals_low_error": {"trials_averaged": int(low_error.sum()), "force": low(0).tolist(),
                                     "moment": low(1).tolist()},
    }


def _per_trial(results: Sequence[Any], kinds: Sequence[str], final_angles: Array, object_min: Array,
               table_min: Array) -> list[dict[str, Any]]:
    return [
        {"kind": k, "status": r.status, "steps": int(r.steps), "final_angle": float(a),
         "final_force": float(r.history[-1, 0]), "final_moment": float(r.history[-1, 1]),
         "min_clearance_object": float(o), "min_clearance_table": float(t),
         "max_slack": float(r.step_records.max_slack)}
        for k, r, a, o, t in zip(kinds, results, final_angles, object_min, table_min)
    ]


def summarize_gripper_run(
    gripper: Any, watcher: Any, results: Sequence[Any], initial_angles: Sequence[float], kinds: Sequence[str],
    wall: float, near_half_pi: bool = True,
) -> dict[str, Any]:
    """The numbers of one run (see the module docstring); ``near_half_pi`` False averages every trial for Fig. 8.

    Raises:
        InvalidInputError: not a hand and a CollisionLimit; results not a non-empty list of recorded
            RefineResult; initial angles and start kinds not one per result; a wall time not ≥ 0.
    """
    as_hand(gripper)
    as_instance(watcher, CollisionLimit, "watcher")
    results = as_results(results, recorded=True,
                         reads=("configuration", "points", "converged", "steps", "status", "history", "trajectory"))
    initial_angles = as_vector(initial_angles, "initial_angles", len(results))
    if len(as_names(kinds, "kinds")) != len(results):
        raise InvalidInputError(f"kinds must name one start kind per result ({len(results)}), got {len(kinds)}", "kinds")
    wall = as_positive(wall, "wall", allow_zero=True)
    traces = [clearance_trace(gripper, watcher, r.configuration) for r in results]
    object_min = np.array([t["object"].min() for t in traces])
    table_min = np.array([t["table"].min() for t in traces])
    penetrating = (object_min < 0) | (table_min < 0)
    final_angles = np.array([fingertip_angle(r.points) for r in results])
    converged = np.array([r.converged for r in results])
    bodies: dict[str, int] = {}
    for t in traces:
        for name in t["offenders"]:
            bodies[name] = bodies.get(name, 0) + 1
    selected = np.abs(final_angles - np.pi / 2) <= NEAR_HALF_PI if near_half_pi else np.ones(len(results), bool)
    steps = sum(int(r.steps) for r in results)
    return {
        "trials": len(results),
        "converged": int(converged.sum()),
        "penetrations": int(penetrating.sum()),
        **_clearance_fields(object_min, table_min),
        **_step_fields(results),
        "penetrating_pairs": bodies,
        **_angle_fields(results, traces, final_angles, initial_angles, selected),
        "by_start_kind": _by_kind(kinds, converged, penetrating, final_angles),
        **_curve_fields(results, selected),
        "per_trial": _per_trial(results, kinds, final_angles, object_min, table_min),
        "wall_seconds": wall,
        "seconds_per_grasp_step": wall / max(1, steps),
    }


def towel_roll_step_problems(results: Sequence[Any], count: int = 48) -> list[QPProblem]:
    """The towel roll's own spread of step problems (``benchmarks/data/step_problems.npz``).

    Binding-collision steps up to a half, relaxed steps up to a sixth, steps with inequality
    rows but nothing binding the rest; only steps that still move (‖Jᵀ Δx*‖∞ ≥ 1e-5, i.e. Δx*
    of 10 µm or more). It predates :func:`~graspqp.bench.select_step_problems` (relative
    threshold, any binding row) and is kept as is: tests and ``perf_step`` use this file.

    Raises:
        InvalidInputError: not a non-empty list of recorded RefineResult, ``count`` not within [0, MAX_PROBLEMS].
    """
    results = as_results(results, recorded=True)
    count = as_count(count, "count", high=MAX_PROBLEMS)
    chosen, free, softened, binding = [], [], [], []
    for r in results:
        records = r.step_records
        for problem, labels, slack in zip(records.problems, records.binding, records.slack):
            if float(np.max(np.abs(problem.q))) < 1e-5:
                continue
            if slack:
                softened.append(problem)
            elif any(label.startswith("collision") for label in labels):
                binding.append(problem)
            elif problem.n_ineq:
                free.append(problem)
    rng = np.random.default_rng(0)
    for group, share in ((binding, count // 2), (softened, count // 6), (free, count)):
        take = min(len(group), share, count - len(chosen))
        if take > 0:
            chosen += [group[i] for i in sorted(rng.choice(len(group), size=take, replace=False))]
    return chosen


def run_gripper_experiment(
    surface: Any, gripper: Any, obstacle: Any, starts: Array, kinds: Sequence[str], max_steps: int,
    record: bool = False, near_half_pi: bool = True, progress: Callable[[str], None] | None = None,
    extra: Callable[[list[Any]], dict[str, Any]] | None = None, restarts: int = 0, seed: int = 0,
) -> tuple[dict[str, dict[str, Any]], list[QPProblem]]:
    """Both runs (:func:`~graspqp.bench.limit_sets`) from the same starts; ``extra(results)``
    adds fields to each run's summary (a model hand's joint fields, :mod:`graspqp.bench.hand_runs`);
    ``restarts`` > 0: each trial is :func:`~graspqp.refinement.refine_hand_with_restarts` (pool
    seeded by ``seed``, the table at z = 0), one result per trial with its final outcome.

    Returns:
        (summary per run, with ``force_closure_soft``; the step problems of the
        ``with_limits`` run if ``record``, :func:`towel_roll_step_problems`, else []).
    """
    from ..refinement import refine_batch, refine_hand_with_restarts

    watcher = penetration_watcher(obstacle)
    initial = [fingertip_angle(gripper.fingertips(q)) for q in starts]
    summaries: dict[str, dict[str, Any]] = {}
    problems: list[QPProblem] = []
    for name, limits in limit_sets(gripper, surface, obstacle).items():
        recording = record and name == "with_limits"
        started = time.perf_counter()
        if restarts:
            results = refine_hand_with_restarts(surface, starts, GRIPPER_LAW, hand=gripper, limits=limits,
                                                table_height=0.0, max_steps=max_steps, restarts=restarts, seed=seed,
                                                record_problems=recording, closure=None)
        else:
            results = refine_batch(surface, starts, GRIPPER_LAW, hand=gripper, restarts=0, limits=limits,
                                   max_steps=max_steps, record_problems=recording, closure=None)
        wall = time.perf_counter() - started
        summaries[name] = summarize_gripper_run(gripper, watcher, results, initial, kinds, wall, near_half_pi)
        summaries[name]["force_closure_soft"] = closure_fractions(surface, results)
        if extra is not None:
            summaries[name].update(extra(results))
        if recording:
            problems = towel_roll_step_problems(results)
        if progress is not None:
            run = summaries[name]
            progress(f"{name}: {run['converged']}/{len(results)} converged, {run['penetrations']} penetrating trials, "
                     f"min clearance {run['min_clearance'] * 1e3:.2f} mm, {wall:.1f} s")
    return summaries, problems
