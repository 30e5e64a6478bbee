"""Speed of the gripper's step QP: per backend on recorded towel-roll steps, and the whole step.

Measured in one run, on this machine:

1. Per backend, on the step problems recorded by ``benchmarks/towel_roll.py``
   (``benchmarks/data/step_problems.npz``, taken in order as one trajectory so stateful
   backends update their workspace): median solve time, median build+solve time (the
   backend's own data conversion/update plus its solve), median checked call (build +
   solve + graspqp's re-check, what a step pays), answers that passed the re-check, and the
   largest distance to a reference step (daqp polished on its active set). Baselines: a
   cvxpy problem rebuilt from constants every step (CLARABEL, OSQP), the naive path.
2. Building the step QP (:func:`graspqp.step.build_step_unchecked`, the stepper's path:
   Jacobian, limits with collision distances, the QPProblem), per configuration of a
   towel-roll trajectory.
3. The whole gripper step, as the refinement loop runs it for one grasp: fingertips →
   surface query → residuals → approximate null-space law → build → solve (default backend,
   checked) → integrate; with and without the collision limits.

Targets (issue 3): the default backend ≤ 60 µs build+solve; the whole gripper step
≤ 150 µs median; the naive cvxpy path ≥ 20x slower than the default.

Run: ``python benchmarks/perf_step.py`` (about one minute on 2 cores).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from typing import Any, Callable, Sequence

import numpy as np

import graspqp as gq
from graspqp.bench import (
    DATA_DIRECTORY,
    limit_sets,
    load_problems,
    measure_backend,
    penetration_watcher,
    polish,
    towel_roll_surface,
    write_results,
)
from graspqp.hands import TwoFingerGripper
from graspqp.limits import ObjectObstacle
from graspqp.refinement import QPStepper, refine_batch, towel_roll_starts
from graspqp.residuals import residuals_from_surface
from graspqp.solvers import available_solvers, default_solver, make_solver
from graspqp.solvers.cvxpy_backend import CvxpyBackend
from graspqp.step import build_step_unchecked, solve_step, take_step

DATA = DATA_DIRECTORY / "step_problems.npz"
TARGET_BUILD_SOLVE = 60e-6
TARGET_WHOLE_STEP = 150e-6
TARGET_RATIO = 20.0


def median_of(function: Callable[[], Any], repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def references(problems) -> list[np.ndarray]:
    solver = make_solver("daqp", fallback=False)
    out = []
    for problem in problems:
        x = solver.solve(problem).x
        polished = polish(problem, x)
        out.append(x if polished is None else polished)
    return out


def backend_table(problems, refs, repeats_fast: int, repeats_slow: int) -> list[dict[str, Any]]:
    rows = []
    candidates: list[tuple[str, Any]] = [(name, name) for name in available_solvers()]
    candidates += [("cvxpy rebuilt per step (CLARABEL)", lambda: CvxpyBackend("CLARABEL", rebuild=True)),
                   ("cvxpy rebuilt per step (OSQP)", lambda: CvxpyBackend("OSQP", rebuild=True))]
    for label, backend in candidates:
        slow = label.startswith(("qpsolvers:", "cvxpy"))
        stats = measure_backend(backend, problems, repeats=repeats_slow if slow else repeats_fast, references=refs)
        entry = stats.to_dict()
        entry["backend"] = label
        rows.append(entry)
        print(f"  {label:36s} build+solve {entry['build_solve_median'] * 1e6:9.1f} µs  checked "
              f"{entry['checked_median'] * 1e6:9.1f} µs  passed {entry['passed']}/{entry['problems']}", flush=True)
    return rows


class OneGraspStep:
    """The refinement loop's work for one grasp and one step, split into timed parts."""

    def __init__(self, surface, gripper, limits) -> None:
        self.surface, self.gripper = surface, gripper
        self.stepper = QPStepper(gripper, limits)
        self.law = gq.get_law("approximate")
        self.scale = surface.characteristic_length

    def sense(self, q):
        tips = self.gripper.fingertips(q[None])
        query = self.surface.query(tips.reshape(-1, 3))
        residuals = residuals_from_surface(query, 1, self.scale)
        desired = 0.05 * self.scale * self.law.displacement(residuals)
        # Row-wise ‖Δx‖ as the loop computes it (three products, no np.linalg call).
        lengths = np.sqrt(desired[..., 0] ** 2 + desired[..., 1] ** 2 + desired[..., 2] ** 2)
        desired *= np.minimum(1.0, 0.05 * self.scale / np.maximum(lengths, 1e-300))[..., None]
        return residuals.normals[0], query.distance, desired[0]

    def build(self, q, sensed):
        normals, distance, desired = sensed
        return build_step_unchecked(self.gripper, q, normals, distance, desired, self.stepper.limits,
                                    self.stepper.settings)

    def whole(self, q):
        normals, distance, desired = self.sense(q)
        stepper = self.stepper
        outcome = take_step(stepper.hand, q, normals, distance, desired, stepper.limits, stepper.settings,
                            stepper.solver)
        return stepper.hand.integrate_unchecked(q, outcome.dq)


def whole_step_timings(surface, gripper, limits, configurations: Sequence[np.ndarray], repeats: int) -> dict[str, float]:
    runner = OneGraspStep(surface, gripper, limits)
    parts: dict[str, list[float]] = {"sense": [], "build": [], "solve": [], "integrate": [], "whole": []}
    solver = runner.stepper.solver
    for q in configurations:
        sensed = runner.sense(q)
        problem, metadata = runner.build(q, sensed)
        outcome = solve_step(problem, metadata, solver)
        parts["sense"].append(median_of(lambda: runner.sense(q), repeats))
        parts["build"].append(median_of(lambda: runner.build(q, sensed), repeats))
        # A fresh problem per solve, as in the loop: the re-check caches per-problem scales
        # and labels, so re-solving one problem object would time less than a step pays.
        fresh = iter([runner.build(q, sensed) for _ in range(repeats)])
        parts["solve"].append(median_of(lambda: solve_step(*next(fresh), solver), repeats))
        # What the stepper calls: its state and the re-checked step need no validation.
        parts["integrate"].append(median_of(lambda: gripper.integrate_unchecked(q, outcome.dq), repeats))
        parts["whole"].append(median_of(lambda: runner.whole(q), repeats))
    return {name: statistics.median(values) for name, values in parts.items()}


def us(seconds: float) -> str:
    return f"{seconds * 1e6:,.1f}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and configurations")
    args = parser.parse_args(argv)
    repeats_fast, repeats_slow, repeats_step = (3, 1, 5) if args.quick else (15, 3, 21)
    config_count = 30 if args.quick else 120

    load_at_start = os.getloadavg()
    problems, meta = load_problems(DATA)
    refs = references(problems)
    print(f"{len(problems)} recorded step problems ({meta.get('source')})")
    rows = backend_table(problems, refs, repeats_fast, repeats_slow)
    by_name = {row["backend"]: row for row in rows}
    default = default_solver()
    naive = by_name["cvxpy rebuilt per step (CLARABEL)"]

    gripper = TwoFingerGripper()
    surface = towel_roll_surface(gripper)
    obstacle = ObjectObstacle(surface)
    starts, _ = towel_roll_starts(gripper, surface, penetration_watcher(obstacle), 12, 2010)
    sets = limit_sets(gripper, surface, obstacle)
    results = refine_batch(surface, starts, "approximate", hand=gripper, limits=sets["with_limits"], max_steps=1500,
                           closure=None)
    configurations = np.concatenate([r.configuration[:-1] for r in results])
    rng = np.random.default_rng(0)
    chosen = configurations[np.sort(rng.choice(len(configurations), size=min(config_count, len(configurations)),
                                               replace=False))]
    steps = {}
    for name, limits in (("with collision limits", sets["with_limits"]),
                         ("joint and step limits only", sets["without_limits"])):
        steps[name] = whole_step_timings(surface, gripper, limits, chosen, repeats_step)
        print(f"whole step, {name}: " + ", ".join(f"{k} {us(v)} µs" for k, v in steps[name].items()), flush=True)

    default_row = by_name[default]
    ratio_build_solve = naive["build_solve_median"] / default_row["build_solve_median"]
    ratio_checked = naive["build_solve_median"] / default_row["checked_median"]
    whole = steps["with collision limits"]["whole"]
    data = {
        "load_average": {"start": load_at_start, "end": os.getloadavg()},
        "problems": len(problems),
        "problem_source": meta,
        "default_backend": default,
        "backends": rows,
        "configurations_timed": int(len(chosen)),
        "whole_step": steps,
        "ratio_naive_cvxpy_over_default_build_solve": ratio_build_solve,
        "ratio_naive_cvxpy_over_default_checked": ratio_checked,
        "targets": {
            "default_build_solve_s": TARGET_BUILD_SOLVE,
            "default_build_solve_met": default_row["build_solve_median"] <= TARGET_BUILD_SOLVE,
            "whole_step_s": TARGET_WHOLE_STEP,
            "whole_step_met": whole <= TARGET_WHOLE_STEP,
            "ratio": TARGET_RATIO,
            "ratio_met": ratio_checked >= TARGET_RATIO,
        },
    }
    lines = [
        "# Step QP speed (towel-roll steps, two-finger gripper)",
        "",
        f"{len(problems)} step problems recorded by `benchmarks/towel_roll.py` (n = 7, 8-15 rows + box), "
        "taken in order as one trajectory; medians over the problems of per-problem medians.",
        "",
        "| backend | solve (µs) | build+solve (µs) | checked call (µs) | passed re-check | max ‖x − ref‖∞ |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        lines.append(f"| {row['backend']} | {us(row['solve_median'])} | {us(row['build_solve_median'])} | "
                     f"{us(row['checked_median'])} | {row['passed']}/{row['problems']} | {row['max_distance']:.1e} |")
    lines += [
        "",
        f"Default backend `{default}`: build+solve {us(default_row['build_solve_median'])} µs "
        f"(target ≤ {TARGET_BUILD_SOLVE * 1e6:.0f}: {'met' if data['targets']['default_build_solve_met'] else 'NOT met'}), "
        f"checked call {us(default_row['checked_median'])} µs.",
        f"Naive path (cvxpy problem rebuilt every step, CLARABEL): {us(naive['build_solve_median'])} µs, "
        f"{ratio_build_solve:.0f}x the default's build+solve and {ratio_checked:.0f}x its checked call "
        f"(target ≥ {TARGET_RATIO:.0f}x: {'met' if data['targets']['ratio_met'] else 'NOT met'}).",
        "",
        f"## The whole gripper step ({len(chosen)} configurations from 12 towel-roll trials, medians)",
        "",
        "| limits | sense: query + residuals + law (µs) | build: Jacobian + limits + QPProblem (µs) | "
        "solve, checked, fresh problem (µs) | integrate (µs) | whole step (µs) |",
        "|---|---|---|---|---|---|",
    ]
    for name, parts in steps.items():
        lines.append(f"| {name} | {us(parts['sense'])} | {us(parts['build'])} | {us(parts['solve'])} | "
                     f"{us(parts['integrate'])} | {us(parts['whole'])} |")
    collision_cost = steps["with collision limits"]["build"] - steps["joint and step limits only"]["build"]
    lines += [
        "",
        f"Target ≤ {TARGET_WHOLE_STEP * 1e6:.0f} µs for the whole step with collision limits: "
        f"{'met' if data['targets']['whole_step_met'] else 'NOT met'} ({us(whole)} µs). The collision limits "
        f"still dominate the build ({us(collision_cost)} µs of it): per step, for the palm and both links, a "
        "broad phase, one FCL distance per nearby body, an exact Newton polish of its closest pair (on Python "
        "floats, ~40-50 µs per body), one distance-field call for the corners of every nearby box, and the "
        "rows' bookkeeping. The solve is daqp (a few µs) plus graspqp's re-check and read-back; the sense part "
        "is the surface query, residuals and law.",
    ]
    lines += [
        "",
        f"Load average (1, 5, 15 min) at start {tuple(round(v, 2) for v in load_at_start)}, at end "
        f"{tuple(round(v, 2) for v in data['load_average']['end'])}: the machine is shared (2 cores, other jobs "
        "running), so absolute times are inflated and noisy; ratios measured in the same run are more robust.",
    ]
    write_results("perf_step", data, "\n".join(lines))
    print("wrote benchmarks/results/perf_step.json and .md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
