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
from typing import Sequence

from graspqp.bench import (
    DATA_DIRECTORY,
    backend_table,
    daqp_references,
    load_problems,
    towel_roll_configurations,
    whole_step_timings,
    write_results,
)
from graspqp.solvers import default_solver

DATA = DATA_DIRECTORY / "step_problems.npz"
TARGET_BUILD_SOLVE = 60e-6
TARGET_WHOLE_STEP = 150e-6
TARGET_RATIO = 20.0


def us(seconds: float) -> str:
    return f"{seconds * 1e6:,.1f}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and configurations")
    parser.add_argument("--barrett", action="store_true", help="time only the Barrett-like hand's step (see below)")
    args = parser.parse_args(argv)
    if args.barrett:
        return barrett_main(args.quick)
    repeats_fast, repeats_slow, repeats_step = (3, 1, 5) if args.quick else (15, 3, 21)
    config_count = 30 if args.quick else 120

    load_at_start = os.getloadavg()
    problems, meta = load_problems(DATA)
    refs = daqp_references(problems)
    print(f"{len(problems)} recorded step problems ({meta.get('source')})")
    rows = backend_table(problems, refs, repeats_fast, repeats_slow, progress=lambda line: print(line, flush=True))
    by_name = {row["backend"]: row for row in rows}
    default = default_solver()
    naive = by_name["cvxpy rebuilt per step (CLARABEL)"]

    surface, gripper, sets, chosen = towel_roll_configurations(config_count)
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


# --------------------------------------------------------------------------- the Barrett-like hand (issue 13)
#
# Kept apart from the gripper's sections above: ``python benchmarks/perf_step.py --barrett``
# times one step of graspqp.hands.barrett_hand(2) on towel-roll configurations and writes
# results/perf_step_barrett.{json,md}.


def barrett_main(quick: bool) -> int:
    from graspqp.bench import barrett_step_speed

    data = barrett_step_speed(count=20 if quick else 60, repeats=5 if quick else 11)
    lines = ["# Barrett-like hand: one step (issue 13)", "", f"Hand: `{data['hand']}`; "
             f"{data['configurations_timed']} towel-roll configurations; medians in µs.", "",
             "| limits | sense | build | solve | integrate | whole |", "|---|---|---|---|---|---|"]
    for name, parts in data["whole_step"].items():
        lines.append(f"| {name} | " + " | ".join(us(parts[k]) for k in ("sense", "build", "solve", "integrate", "whole"))
                     + " |")
    lines += ["", f"Target: whole step with collision limits ≤ {data['target_s'] * 1e6:.0f} µs median: "
              f"{'met' if data['target_met'] else 'not met'} (load average {data['load_average']['start'][0]:.1f} at "
              "the start; absolute times on a shared machine are inflated)."]
    for line in lines[6:-2]:
        print(line, flush=True)
    json_path, md_path = write_results("perf_step_barrett", data, "\n".join(lines))
    print(f"wrote {json_path} and {md_path.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
