"""Experiment 3 of the paper: the two-finger gripper on a squirt bottle and a detergent bottle.

Platt, Fagg, Grupen (2010), Section VII-C: the approximate null-space law from random
configurations, 28 trials on a squirt bottle and 31 on a detergent bottle; "the grasp
controller tended away from grasp configurations that caused the manipulator to collide
with the table", and Figs. 9 and 10 show the force and moment residuals averaged over the
trials falling to low values.

Here the objects are the bundled real scans (``meshes/mustard_bottle.stl``: YCB
006_mustard_bottle, the squirt bottle; ``meshes/bleach_cleanser.stl``: YCB
021_bleach_cleanser, the detergent bottle; see ``meshes/README.md``) standing on a table at
z = 0, as :class:`graspqp.surfaces.offset.OffsetSurface` with the gripper's fingertip radius.
The protocol is the towel roll's (``benchmarks/towel_roll.py``): the same gripper, the same
two runs (without and with collision limits; the collision limits use the convex slab hulls
of the scan, a conservative stand-in), seeded random starts (two fingertip centres sampled on
the offset surface, facing away from each other, within the aperture range; random palm spin
about their line; every start collision-free), penetrations counted along whole trajectories
on the scan itself.

Run: ``python benchmarks/bottles.py`` (a few minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from graspqp.bench import (
    BOTTLES,
    EXPERIMENT_SEED,
    GRIPPER_MAX_STEPS,
    RESULTS_DIRECTORY,
    bottle_surface,
    closure_markdown,
    penetration_watcher,
    run_gripper_experiment,
    write_results,
)
from graspqp.hands import TwoFingerGripper
from graspqp.limits import ObjectObstacle
from graspqp.refinement import bottle_starts


def plot_figure(summaries: dict[str, dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for color, (name, run) in zip(("C0", "C1"), summaries.items()):
        curves = run["mean_residuals"]
        label = f"{name.replace('_', ' ')}, all {run['trials']} trials"
        axes[0].semilogy(curves["force"], color=color, label=label)
        axes[1].semilogy(curves["moment"], color=color, label=label)
        low = run["mean_residuals_low_error"]
        if low["trials_averaged"]:
            label = f"{name.replace('_', ' ')}, {low['trials_averaged']} low-error trials"
            axes[0].semilogy(low["force"], color=color, ls="--", label=label)
            axes[1].semilogy(low["moment"], color=color, ls="--", label=label)
    axes[0].set_title("(a) average force residual ‖f‖")
    axes[1].set_title("(b) average moment residual ‖m‖/L")
    for axis in axes:
        axis.set_xlabel("controller step")
        axis.legend(fontsize=8)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def markdown(report: dict[str, Any], max_steps: int) -> str:
    lines = [
        "# Experiment 3: squirt bottle and detergent bottle (paper Section VII-C, Figs. 9 and 10)",
        "",
        "Gripper, law and protocol as in `towel_roll.md`: approximate null space, two runs from the same seeded "
        f"starts, budget {max_steps} steps, converged = ‖f‖ ≤ 1e-4 and ‖m‖/L ≤ 1e-4 with the fingertips on the "
        "surface; penetrations = trials in which the palm or a link ever came closer than 0 to the scan, or any "
        "body to the table, along the whole trajectory.",
        "",
        "| object | run | trials | converged | low error (‖f‖, ‖m‖/L ≤ 1e-2) | penetrating trials | "
        "min clearance (mm) | final ‖f‖ median | final ‖m‖/L median | collision binding (trials) | "
        "relaxed a row (trials; largest slack) | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, entry in report["objects"].items():
        for run in ("without_limits", "with_limits"):
            r = entry[run]
            lines.append(
                f"| {name.replace('_', ' ')} | {run.replace('_', ' ')} | {r['trials']} | {r['converged']} | "
                f"{r['low_error']} | {r['penetrations']} | {r['min_clearance'] * 1e3:.2f} | "
                f"{r['final_force_median']:.1e} | {r['final_moment_median']:.1e} | "
                f"{r['trials_with_collision_binding']} | {r['trials_with_slack']}; {r['max_slack'] * 1e3:.3f} mm | "
                f"{r['wall_seconds']:.0f} |")
    lines += ["", "Force closure of the final grasps (soft contacts, 8 edges):", ""]
    for name, entry in report["objects"].items():
        for run in ("without_limits", "with_limits"):
            lines.append(f"- {name.replace('_', ' ')}, {run.replace('_', ' ')}: "
                         f"{closure_markdown(entry[run]['force_closure_soft'], entry[run]['trials'])}")
    lines += ["", "Statuses:", ""]
    for name, entry in report["objects"].items():
        for run in ("without_limits", "with_limits"):
            lines.append(f"- {name.replace('_', ' ')}, {run.replace('_', ' ')}: {entry[run]['statuses']}; "
                         f"pairs below zero: {entry[run]['penetrating_pairs'] or 'none'}")
    lines += [
        "",
        "Figures: `bottles_fig9_squirt.png`, `bottles_fig10_detergent.png`: force and moment residuals averaged "
        "over all trials of each run (solid) and over the trials ending at low error, ‖f‖ and ‖m‖/L ≤ 1e-2 "
        "(dashed); each trial is held at its final value after it stopped.",
        "",
        "## Against the paper",
        "",
    ]
    for name, entry in report["objects"].items():
        w, wo = entry["with_limits"], entry["without_limits"]
        lines.append(
            f"- {name.replace('_', ' ')}: the paper reports low-error grasps and no trouble with the table. Here, "
            f"without collision limits, {wo['converged']}/{wo['trials']} converge and {wo['low_error']} reach low "
            f"error, but {wo['penetrations']} trials pass a hand body through the scan or the table (deepest "
            f"{-wo['deepest_penetration'] * 1e3:.1f} mm): the law alone does not keep this hand clear, unlike what "
            f"the paper saw. With collision limits: 0 expected, {w['penetrations']} seen (min clearance "
            f"{w['min_clearance'] * 1e3:.2f} mm); {w['converged']}/{w['trials']} converge and {w['low_error']} reach "
            f"low error; of the {w['trials'] - w['converged']} that do not converge, "
            f"{w['unconverged_held_by_a_limit']} end held by a limit (a link against the object's hull, the palm or "
            "a fingertip at the table) with the law still asking to move, the rest stall as without limits."
        )
    lines += [
        "- The scans are not convex (the law's convergence results assume convexity) and scan noise makes the "
        "normals rough: some trials stall at residuals around 1e-2 even without limits.",
        "- The collision limits see the scan through convex slab hulls, which fill concavities within a slab, "
        "so they can be stricter than the scan itself near a waist or a handle.",
        "- Relaxed rows: linearization errors of one step leave a row violated by micrometres now and then; the "
        "next step relaxes it by exactly that (largest slack in the table) and moves back.",
    ]
    return "\n".join(lines)


def run_bottle(name: str, index: int, gripper: Any, args: argparse.Namespace) -> dict[str, Any]:
    """Both runs on one bottle, their figure, and the bottle's entry of the report (``gripper``: the
    two-finger gripper, or with ``--hand barrett`` the Barrett-like hand, whose runs add its joint fields)."""
    spec = BOTTLES[name]
    surface = bottle_surface(name, gripper)
    obstacle = ObjectObstacle(surface)
    trials = max(2, int(round(spec["trials"] * args.trials_scale)))
    starts, kinds = bottle_starts(gripper, surface, penetration_watcher(obstacle), trials, args.seed + index)
    print(f"{name}: {surface.describe()}, {trials} starts", flush=True)
    extra = None
    if args.hand == "barrett":
        from graspqp.bench import hand_run_fields

        extra = lambda results: hand_run_fields(gripper, surface, results)  # noqa: E731
    summaries, _ = run_gripper_experiment(surface, gripper, obstacle, starts, kinds, args.max_steps, near_half_pi=False,
                                          progress=lambda line: print(line, flush=True), extra=extra)
    for run in summaries.values():
        finals = np.array([[t["final_force"], t["final_moment"]] for t in run["per_trial"]])
        run["final_force_median"] = float(np.median(finals[:, 0]))
        run["final_moment_median"] = float(np.median(finals[:, 1]))
    suffix = "_barrett" if args.hand == "barrett" else ""
    plot_figure(summaries, RESULTS_DIRECTORY / f"bottles{suffix}_fig{spec['figure']}_{name.split('_')[0]}.png",
                f"{name.replace('_', ' ')}: {trials} trials, approximate null-space law")
    return {"mesh": f"meshes/{spec['mesh']}.stl", "surface": surface.describe(), "obstacle": repr(obstacle),
            "paper_trials": spec["trials"], **summaries}


def barrett_section(text: str, report: dict[str, Any]) -> str:
    """The report with the Barrett-like hand: its figures' names and a table of its joints."""
    text = text.replace("Gripper, law and protocol", f"Hand `{report['hand']}`; law and protocol", 1)
    text = text.replace("`bottles_fig9_squirt.png`, `bottles_fig10_detergent.png`",
                        "`bottles_barrett_fig9_squirt.png`, `bottles_barrett_fig10_detergent.png`")
    lines = ["", "", "## The hand's joints", "",
             "| object | run | largest joint-range violation (rad) | coupling residual (rad) | joint-limit rows binding "
             "(trials) | real fingertips' final gap, median (m) |", "|---|---|---|---|---|---|"]
    for name, entry in report["objects"].items():
        for run in ("without_limits", "with_limits"):
            r = entry[run]
            lines.append(f"| {name.replace('_', ' ')} | {run.replace('_', ' ')} | {r['joint_limit_violation']:.1e} | "
                         f"{r['coupling_residual']:.1e} | {r['joint_binding'] or 'none'} | "
                         f"{[round(v, 4) for v in r['real_fingertip_gap']['median']]} |")
    return text + "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=EXPERIMENT_SEED)
    parser.add_argument("--max-steps", type=int, default=GRIPPER_MAX_STEPS)
    parser.add_argument("--trials-scale", type=float, default=1.0, help="fraction of the paper's trial counts")
    parser.add_argument("--hand", choices=("gripper", "barrett"), default="gripper",
                        help="barrett: the Barrett-like hand, fingers 1+2 as one virtual finger (results bottles_barrett)")
    args = parser.parse_args(argv)

    if args.hand == "barrett":
        from graspqp.hands import barrett_hand

        gripper: Any = barrett_hand(2)
    else:
        gripper = TwoFingerGripper()
    report: dict[str, Any] = {"experiment": "bottles (paper Section VII-C)", "hand": gripper.describe(),
                              "law": "approximate", "seed": args.seed, "max_steps": args.max_steps, "objects": {}}
    started = time.perf_counter()
    for index, name in enumerate(BOTTLES):
        report["objects"][name] = run_bottle(name, index, gripper, args)
    report["wall_seconds"] = time.perf_counter() - started
    text = markdown(report, args.max_steps)
    if args.hand == "barrett":
        text = barrett_section(text, report)
    json_path, md_path = write_results("bottles_barrett" if args.hand == "barrett" else "bottles", report, text)
    print(f"wrote {json_path} and {md_path.name} in {report['wall_seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
