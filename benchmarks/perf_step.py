"""Speed of the gripper's step: the step QP per backend, and the whole step per part, before and after.

Measured in one run, on this machine:

1. Per backend, on the step problems recorded by ``benchmarks/towel_roll.py``
   (``benchmarks/data/step_problems.npz``, taken in order as one trajectory so stateful
   backends update their workspace): median solve, build+solve and checked call, answers
   that passed the re-check, the largest distance to a reference step; baselines: a cvxpy
   problem rebuilt from constants every step (CLARABEL, OSQP).
2. The whole gripper step as the refinement loop runs it for one grasp (fingertips →
   surface query → residuals → approximate law → build: Jacobian, limits, QPProblem →
   checked solve → integrate), per part, with the collision limits and with joint and step
   limits only, on the bundled mustard bottle (a 16k-face YCB scan) and on the towel roll
   (the analytic cylinder), at configurations taken from refined trajectories.
3. Batched gripper refinement: ``refine_batch`` on 64 seeded starts for a fixed number of
   steps; wall time per trial-step (time / the steps the trials took).

Parts 2 and 3 run in subprocesses, one per source tree, alternating (new, old, old, new...)
so the machine's load falls on both: this tree and, with ``--baseline PATH`` (default
``/tmp/old-graspqp-speed`` when it exists: ``git worktree add /tmp/old-graspqp-speed
998bc2a``, session 5's start, before collision rows that cannot bind were left out), an older checkout. Every tree times the same configurations and starts (made
once, by this tree) through public names both trees have.

Targets (issue 11): whole step with collision limits on the mustard bottle ≤ 150 µs;
batched gripper refinement ≤ 50 µs per trial-step in a batch of 64.

Run: ``python benchmarks/perf_step.py`` (a few minutes on 2 cores; ``--quick`` for a smoke run);
``python benchmarks/perf_step.py --barrett`` for the Barrett-like hand (same ``--baseline``).
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

HERE = Path(__file__).resolve()
ROOT = HERE.parent.parent
DEFAULT_BASELINE = Path("/tmp/old-graspqp-speed")
TARGET_WHOLE_STEP = 150e-6
TARGET_BATCH_STEP = 50e-6
BATCH_SIZE = 64
PARTS = ("sense", "build", "solve", "integrate", "whole")
SCENES = ("mustard_bottle", "towel_roll")
LIMIT_SETS = {"with_limits": "with collision limits", "without_limits": "joint and step limits only"}


def us(seconds: float) -> str:
    return f"{seconds * 1e6:,.1f}"


# --------------------------------------------------------------------------- scenes (both trees)


def scene(name: str) -> tuple[Any, Any, Any, dict[str, list]]:
    """(surface, gripper, obstacle, limit sets) of a scene, through public names."""
    from graspqp.bench import bottle_surface, limit_sets, towel_roll_surface
    from graspqp.hands import TwoFingerGripper
    from graspqp.limits import ObjectObstacle

    gripper = TwoFingerGripper()
    surface = bottle_surface("squirt_bottle", gripper) if name == "mustard_bottle" else towel_roll_surface(gripper)
    obstacle = ObjectObstacle(surface)
    return surface, gripper, obstacle, limit_sets(gripper, surface, obstacle)


def plain_loop(refine_batch: Any) -> dict[str, int]:
    """``restarts=0`` where the tree's refine_batch restarts a gripper by default (the baseline
    tree may predate the keyword, and then never restarts)."""
    return {"restarts": 0} if "restarts" in inspect.signature(refine_batch).parameters else {}


def make_inputs(name: str, configurations: int, trajectories: int, seed: int = 2010) -> dict[str, np.ndarray]:
    """Configurations from refined trajectories (with collision limits) and 64 batch starts."""
    from graspqp.bench import penetration_watcher
    from graspqp.refinement import bottle_starts, refine_batch, towel_roll_starts

    surface, gripper, obstacle, sets = scene(name)
    starts_of = bottle_starts if name == "mustard_bottle" else towel_roll_starts
    starts, _ = starts_of(gripper, surface, penetration_watcher(obstacle), BATCH_SIZE, seed)
    results = refine_batch(surface, starts[:trajectories], "approximate", hand=gripper, limits=sets["with_limits"],
                           max_steps=1500, **plain_loop(refine_batch), closure=None)
    visited = np.concatenate([r.configuration[:-1] for r in results])
    rng = np.random.default_rng(0)
    chosen = visited[np.sort(rng.choice(len(visited), size=min(configurations, len(visited)), replace=False))]
    return {"configurations": chosen, "starts": starts}


def probe(inputs_path: Path, repeats: int, batch_steps: int) -> dict[str, Any]:
    """Every scene's per-part medians (one grasp) and batch per-trial-step times, in this process's tree."""
    from graspqp.bench import whole_step_timings
    from graspqp.refinement import refine_batch

    inputs = np.load(inputs_path)
    out: dict[str, Any] = {}
    for name in SCENES:
        surface, gripper, _, sets = scene(name)
        configurations, starts = inputs[f"{name}.configurations"], inputs[f"{name}.starts"]
        for key in LIMIT_SETS:
            parts = whole_step_timings(surface, gripper, sets[key], configurations, repeats)
            started = time.perf_counter()
            results = refine_batch(surface, starts, "approximate", hand=gripper, limits=sets[key],
                                   max_steps=batch_steps, **plain_loop(refine_batch), closure=None)
            wall = time.perf_counter() - started
            trial_steps = int(sum(r.steps for r in results))
            parts["batch_trial_step"] = wall / max(1, trial_steps)
            parts["batch_trial_steps"] = trial_steps
            out[f"{name}.{key}"] = parts
    return out


# --------------------------------------------------------------------------- before/after


def run_probe(tree: Path, inputs_path: Path, repeats: int, batch_steps: int) -> dict[str, Any]:
    """:func:`probe` in a subprocess with ``tree`` on PYTHONPATH (and as working directory)."""
    environment = dict(os.environ, PYTHONPATH=str(tree))
    command = [sys.executable, str(HERE), "--probe", str(inputs_path), "--repeats", str(repeats),
               "--batch-steps", str(batch_steps)]
    done = subprocess.run(command, cwd=tree, env=environment, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"probe in {tree} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare(trees: dict[str, Path], inputs_path: Path, rounds: int, repeats: int,
            batch_steps: int) -> dict[str, dict[str, dict[str, float]]]:
    """Per tree, per scene/limit set, per part: the median over ``rounds`` alternating probes."""
    runs: dict[str, list[dict[str, Any]]] = {label: [] for label in trees}
    order = list(trees)
    for index in range(rounds):
        for label in (order if index % 2 == 0 else order[::-1]):
            print(f"  round {index + 1}: {label} ({trees[label]})", flush=True)
            runs[label].append(run_probe(trees[label], inputs_path, repeats, batch_steps))
    summary: dict[str, dict[str, dict[str, float]]] = {}
    for label, probes in runs.items():
        summary[label] = {key: {part: statistics.median(p[key][part] for p in probes) for part in probes[0][key]}
                          for key in probes[0]}
    return summary


# --------------------------------------------------------------------------- report


def step_table(summary: dict[str, dict[str, dict[str, float]]]) -> list[str]:
    """Markdown rows: per scene, limit set and tree, the parts, the whole step and the batch step."""
    lines = [
        "| object | limits | tree | sense (µs) | build (µs) | checked solve (µs) | integrate (µs) | whole step (µs) | "
        f"batch of {BATCH_SIZE}, per trial-step (µs) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in SCENES:
        for key, label in LIMIT_SETS.items():
            for tree, values in summary.items():
                parts = values[f"{name}.{key}"]
                lines.append(f"| {name.replace('_', ' ')} | {label} | {tree} | "
                             + " | ".join(us(parts[p]) for p in PARTS) + f" | {us(parts['batch_trial_step'])} |")
    return lines


def ratio_lines(summary: dict[str, dict[str, dict[str, float]]]) -> list[str]:
    """new/old ratios of the whole step and the batch step, when a baseline ran."""
    if "before" not in summary:
        return []
    lines = ["", "Ratios after/before (same run):", ""]
    for name in SCENES:
        for key, label in LIMIT_SETS.items():
            old, new = summary["before"][f"{name}.{key}"], summary["after"][f"{name}.{key}"]
            lines.append(f"- {name.replace('_', ' ')}, {label}: build {new['build'] / old['build']:.2f}, "
                         f"whole step {new['whole'] / old['whole']:.2f}, "
                         f"batch per trial-step {new['batch_trial_step'] / old['batch_trial_step']:.2f}")
    return lines


def backend_rows(repeats_fast: int, repeats_slow: int) -> tuple[list[dict[str, Any]], list[str]]:
    """Part 1: the per-backend table on the recorded towel-roll step problems."""
    from graspqp.bench import DATA_DIRECTORY, backend_table, daqp_references, load_problems

    problems, meta = load_problems(DATA_DIRECTORY / "step_problems.npz")
    refs = daqp_references(problems)
    rows = backend_table(problems, refs, repeats_fast, repeats_slow, progress=lambda line: print(line, flush=True))
    lines = [
        f"## The step QP per backend ({len(problems)} towel-roll step problems, n = 7, 8-15 rows + box)",
        "",
        "| backend | solve (µs) | build+solve (µs) | checked call (µs) | passed re-check | max ‖x − ref‖∞ |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        lines.append(f"| {row['backend']} | {us(row['solve_median'])} | {us(row['build_solve_median'])} | "
                     f"{us(row['checked_median'])} | {row['passed']}/{row['problems']} | {row['max_distance']:.1e} |")
    return rows, lines


def markdown(summary: dict[str, Any], backend_lines: list[str], settings: dict[str, Any]) -> str:
    after = summary["after"]
    whole = after["mustard_bottle.with_limits"]["whole"]
    batch = after["mustard_bottle.with_limits"]["batch_trial_step"]
    lines = [
        "# Gripper step speed (two-finger gripper; mustard bottle scan and towel roll)",
        "",
        f"Whole step, one grasp: medians over {settings['configurations']} configurations per object (from refined "
        f"trajectories with collision limits) of per-configuration medians of {settings['repeats']} calls. Batch: "
        f"`refine_batch` on {BATCH_SIZE} seeded starts, {settings['batch_steps']} steps at most, wall time per "
        f"trial-step. Medians over {settings['rounds']} alternating subprocess rounds per tree"
        + (f"; `before` is `{settings['baseline']}`." if "before" in summary else "."),
        "",
        *step_table(summary),
        *ratio_lines(summary),
        "",
        f"Targets on the mustard bottle with collision limits: whole step ≤ {us(TARGET_WHOLE_STEP)} µs: "
        f"{'met' if whole <= TARGET_WHOLE_STEP else 'NOT met'} ({us(whole)} µs); batch ≤ {us(TARGET_BATCH_STEP)} µs "
        f"per trial-step: {'met' if batch <= TARGET_BATCH_STEP else 'NOT met'} ({us(batch)} µs).",
        "",
        "Where the time goes. With collision limits on the scan, the stepper builds the QP with only the rows that "
        "can bind for steps like the unconstrained one (graspqp.limits.row_pruning): per body a threshold T_b = "
        "d_safe + (2 r_b + 0.5 mm)/ξ, r_b the largest corner displacement of the unconstrained step; the rows kept are "
        "the full build's bit for bit, every row left out has d ≥ T_b, and the solution's own reach is checked against "
        "T_b (the full problem is built and solved when the check fails, ~2 % of the mustard bottle's steps), so the "
        "answer is the full QP's. Late in a trajectory T_b is a few mm instead of the 30 mm detection distance, so "
        "most candidate slab hulls, their GJK pairs and their edge searches are skipped. What remains per step: one "
        "compiled call for the candidate hulls and corner maxima, the GJK pairs and edge search of the hulls within "
        "T_b, the reach (corner Jacobians of the palm and links, ~20-40 µs) and the Python around them. The sense part "
        "is two FCL BVH queries and the residuals and law; the checked solve is daqp and graspqp's re-check. In the "
        "batch only the sense part is batched; each trial's build and checked solve still run one after another.",
        "",
        *backend_lines,
        "",
        f"Load average (1, 5, 15 min) at start {settings['load_start']}, at end {settings['load_end']}: the machine "
        "is shared, so absolute times are inflated and noisy; the before/after ratios of one run are more robust.",
    ]
    return "\n".join(lines)


def parse(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, configurations and rounds")
    parser.add_argument("--baseline", type=Path, default=DEFAULT_BASELINE if DEFAULT_BASELINE.is_dir() else None,
                        help="an older source tree to time in the same run (default /tmp/old-graspqp-speed if present)")
    parser.add_argument("--no-baseline", action="store_true", help="time this tree only")
    parser.add_argument("--rounds", type=int, default=None)
    parser.add_argument("--probe", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--repeats", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--batch-steps", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--barrett", action="store_true", help="time only the Barrett-like hand's step (see below)")
    parser.add_argument("--barrett-probe", action="store_true", help=argparse.SUPPRESS)
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse(argv)
    if args.barrett_probe:
        print(json.dumps(barrett_probe(args.quick)))
        return 0
    if args.barrett:
        return barrett_main(args.quick, None if args.no_baseline else args.baseline, args.rounds)
    repeats = args.repeats or (3 if args.quick else 7)
    batch_steps = args.batch_steps or (5 if args.quick else 20)
    if args.probe is not None:
        print(json.dumps(probe(args.probe, repeats, batch_steps)))
        return 0
    from graspqp.bench import write_results

    load_start = tuple(round(v, 2) for v in os.getloadavg())
    configurations, trajectories = (12, 2) if args.quick else (60, 8)
    rounds = args.rounds or (1 if args.quick else 2)
    with tempfile.TemporaryDirectory() as scratch:
        inputs_path = Path(scratch) / "inputs.npz"
        inputs = {}
        for name in SCENES:
            print(f"configurations and starts: {name}", flush=True)
            for key, value in make_inputs(name, configurations, trajectories).items():
                inputs[f"{name}.{key}"] = value
        np.savez(inputs_path, **inputs)
        trees = {"after": ROOT}
        if args.baseline is not None and not args.no_baseline:
            trees["before"] = args.baseline.resolve()
        summary = compare(trees, inputs_path, rounds, repeats, batch_steps)
    rows, backend_lines = backend_rows(*((3, 1) if args.quick else (15, 3)))
    settings = {"configurations": configurations, "repeats": repeats, "batch_steps": batch_steps, "rounds": rounds,
                "baseline": str(trees.get("before", "")), "load_start": load_start,
                "load_end": tuple(round(v, 2) for v in os.getloadavg())}
    data = {"settings": settings, "whole_step": summary, "backends": rows,
            "targets": {"whole_step_s": TARGET_WHOLE_STEP, "batch_trial_step_s": TARGET_BATCH_STEP}}
    write_results("perf_step", data, markdown(summary, backend_lines, settings))
    print("wrote benchmarks/results/perf_step.json and .md")
    return 0


# --------------------------------------------------------------------------- the Barrett-like hand (issue 13)
#
# Kept apart from the gripper's sections above: ``python benchmarks/perf_step.py --barrett``
# times one step of graspqp.hands.barrett_hand(2) on towel-roll configurations, in this tree and
# (``--baseline``, as above) in the older one, and writes results/perf_step_barrett.{json,md}.


def barrett_probe(quick: bool) -> dict[str, Any]:
    """This process's tree: :func:`graspqp.bench.barrett_step_speed` (same configurations in every tree: same seed)."""
    from graspqp.bench import barrett_step_speed

    return barrett_step_speed(count=20 if quick else 60, repeats=5 if quick else 11)


def barrett_main(quick: bool, baseline: Path | None, rounds: int | None = None) -> int:
    """The Barrett-like hand's step in this tree and, with a baseline, in the older one too (one run,
    subprocesses alternating after, before, before, after...; per part the median over the rounds)."""
    from graspqp.bench import write_results

    trees = {"after": ROOT} if baseline is None else {"after": ROOT, "before": baseline.resolve()}
    probes: dict[str, list[dict[str, Any]]] = {label: [] for label in trees}
    for index in range(rounds or (1 if quick else 2)):
        for label in (list(trees) if index % 2 == 0 else list(trees)[::-1]):
            tree = trees[label]
            print(f"  round {index + 1}: {label} ({tree})", flush=True)
            command = [sys.executable, str(HERE), "--barrett-probe"] + (["--quick"] if quick else [])
            done = subprocess.run(command, cwd=tree, env=dict(os.environ, PYTHONPATH=str(tree)), capture_output=True,
                                  text=True, check=False)
            if done.returncode != 0:
                raise RuntimeError(f"Barrett probe in {tree} failed:\n{done.stderr[-3000:]}")
            probes[label].append(json.loads(done.stdout.strip().splitlines()[-1]))
    runs = {}
    for label, found in probes.items():
        runs[label] = dict(found[0], whole_step={name: {part: statistics.median(p["whole_step"][name][part] for p in found)
                                                        for part in parts} for name, parts in found[0]["whole_step"].items()})
        runs[label]["target_met"] = runs[label]["whole_step"]["with collision limits"]["whole"] <= runs[label]["target_s"]
    data = dict(runs["after"], trees={label: str(tree) for label, tree in trees.items()},
                before=runs.get("before"))
    lines = ["# Barrett-like hand: one step (issue 13)", "", f"Hand: `{data['hand']}`; "
             f"{data['configurations_timed']} towel-roll configurations; medians in µs"
             + (f"; `before` is `{trees['before']}`, timed in the same run" if "before" in trees else "")
             + f"; medians over {len(next(iter(probes.values())))} alternating subprocess rounds per tree.", "",
             "| limits | tree | sense | build | solve | integrate | whole |", "|---|---|---|---|---|---|---|"]
    for name in data["whole_step"]:
        for label, run in runs.items():
            parts = run["whole_step"][name]
            lines.append(f"| {name} | {label} | "
                         + " | ".join(us(parts[k]) for k in ("sense", "build", "solve", "integrate", "whole")) + " |")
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
