"""Experiment 2 of the paper, reproduced and fixed: a two-finger hand grasping a towel roll.

Platt, Fagg, Grupen (2010), Section VII-B: the approximate null-space law grasped a vertical
towel roll (0.10 m diameter, 0.20 m tall) with a Barrett hand in a two-contact "virtual
finger" grasp, 58 trials from random configurations. Most grasps ended with the fingertip
line orthogonal to the roll's axis (Fig. 7b, peak at π/2); a few were stopped near 0.45 rad
because the palm hit the object: "one of the grasp contacts was on the top of the cylinder,
while the other was on the side", and the controller knew nothing of the hand.

Here the hand is :class:`graspqp.hands.TwoFingerGripper` (floating palm + aperture joint,
Barrett-like dimensions), the roll is the analytic offset cylinder
``Cylinder(0.05, 0.20, rho, center=(0, 0, 0.10))`` standing on a table at z = 0, and every
step is the step QP. Two runs from the same 58 seeded starts (a quarter with one fingertip
on the top and one on the side, the rest side/side; random palm orientation about the
fingertip line; every start collision-free):

* ``without_limits``: joint (aperture range) and step limits only — the paper's controller,
  which knows the hand's aperture but not its palm;
* ``with_limits``: plus the collision limits (palm and links vs the roll, every body incl.
  the fingertips vs the table).

For each run: trials converged (‖f‖ ≤ 1e-4 and ‖m‖/L ≤ 1e-4 within the step budget, the
fingertips touching), penetrations (trials in which the palm or a finger link ever came
closer than 0 to the roll, or any hand body to the table, along the whole trajectory,
distances exact), min_clearance, the final angle between the fingertip line and the roll's
axis (Fig. 7) and the residuals averaged over the trials that end near π/2 (Fig. 8).

Also records a set of step problems from the ``with_limits`` run to
``benchmarks/data/step_problems.npz`` (for ``tests/step/test_solve.py`` and
``benchmarks/perf_step.py``).

The runs and their numbers are :func:`graspqp.bench.run_gripper_experiment`; this script
writes the results, the figures and the report.

Run: ``python benchmarks/towel_roll.py`` (about a minute on 2 cores).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from graspqp.bench import (
    DATA_DIRECTORY,
    EXPERIMENT_SEED,
    GRIPPER_LAW,
    GRIPPER_MAX_STEPS,
    RESULTS_DIRECTORY,
    TOWEL_ROLL_TRIALS,
    closure_markdown,
    penetration_watcher,
    run_gripper_experiment,
    save_problems,
    towel_roll_surface,
    write_results,
)
from graspqp.hands import TwoFingerGripper
from graspqp.limits import ObjectObstacle
from graspqp.refinement import towel_roll_starts
from graspqp.refinement.hand_escapes import DEFAULT_ATTEMPT_STEPS


# --------------------------------------------------------------------------- plots


def plot_angles(runs: dict[str, dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 4, figsize=(15, 3.4), sharey=True)
    bins = np.linspace(0, np.pi / 2, 11)
    first = next(iter(runs.values()))
    axes[0].hist(first["initial_angle"], bins=bins, color="0.6")
    axes[0].set_title("(a) before (all trials)", fontsize=9)
    without = runs["without_limits"]
    axes[1].hist(without["angle_if_stopped_at_first_penetration"], bins=bins, color="C1")
    axes[1].set_title("(b) no collision limits, stopped at\nfirst penetration (as the paper's operator)", fontsize=9)
    for axis, (name, run) in zip(axes[2:], runs.items()):
        axis.hist(run["final_angle"], bins=bins, color="C0" if name == "with_limits" else "C3")
        axis.set_title(f"(b) after, {name.replace('_', ' ')}", fontsize=9)
    for axis in axes:
        axis.set_xlabel("angle between fingertip line and roll axis (rad)")
        axis.axvline(np.pi / 2, color="k", lw=0.8, ls=":")
    axes[0].set_ylabel("trials")
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def plot_residuals(runs: dict[str, dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for name, run in runs.items():
        curves = run["mean_squared_residuals"]
        label = f"{name.replace('_', ' ')} ({curves['trials_averaged']} trials)"
        axes[0].semilogy(curves["force_sq"], label=label)
        axes[1].semilogy(curves["moment_sq"], label=label)
    axes[0].set_title("(a) average squared force residual ‖f‖²")
    axes[1].set_title("(b) average squared moment residual (‖m‖/L)²")
    for axis in axes:
        axis.set_xlabel("controller step")
        axis.legend(fontsize=8)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def markdown(summaries: dict[str, dict[str, Any]], surface, gripper, trials: int, seed: int, max_steps: int) -> str:
    w, wo = summaries["with_limits"], summaries["without_limits"]

    def row(label, key, fmt="{}"):
        return f"| {label} | {fmt.format(wo[key])} | {fmt.format(w[key])} |"

    half_pi_wo = wo["final_angle_within_0.25_of_half_pi"]
    half_pi_w = w["final_angle_within_0.25_of_half_pi"]
    lines = [
        "# Experiment 2: towel roll, two-finger gripper (paper Section VII-B, Figs. 7 and 8)",
        "",
        f"Object: `{surface.describe()}` (analytic offset cylinder, axis z, standing on a table at z = 0).",
        f"Hand: `{gripper.describe()}`.",
        f"Law: approximate null space (damping 0.01); {trials} seeded starts (seed {seed}), "
        f"{summaries['with_limits']['by_start_kind'].get('top/side', {}).get('trials', 0)} top/side; "
        f"budget {max_steps} steps; converged = ‖f‖ ≤ 1e-4 and ‖m‖/L ≤ 1e-4 with the fingertips on the surface.",
        "",
        "| | without collision limits | with collision limits |",
        "|---|---|---|",
        row("trials", "trials"),
        row("converged", "converged"),
        row("penetrating trials (palm/link vs roll, any body vs table)", "penetrations"),
        row("  of which palm/link vs roll", "penetrations_object"),
        row("  of which a body vs the table", "penetrations_table"),
        row("min clearance (m)", "min_clearance", "{:.4f}"),
        row("trials ending within 0.25 rad of π/2", "final_angle_within_0.25_of_half_pi"),
        row("median steps (converged)", "steps_median_converged"),
        row("trials where a collision row was binding", "trials_with_collision_binding"),
        row("trials that needed slack (a violated row relaxed)", "trials_with_slack"),
        row("largest slack (m)", "max_slack", "{:.1e}"),
        row("wall time (s)", "wall_seconds", "{:.1f}"),
        "",
        "Force closure of the final grasps (soft contacts, 8 edges): without collision limits "
        f"{closure_markdown(wo['force_closure_soft'], wo['trials'])}; with them "
        f"{closure_markdown(w['force_closure_soft'], w['trials'])}.",
        "",
        "Per start kind:",
        "",
        "| start | trials | converged (without / with) | penetrating (without / with) | median final angle (without / with) |",
        "|---|---|---|---|---|",
    ]
    for kind in sorted(w["by_start_kind"]):
        a, b = wo["by_start_kind"][kind], w["by_start_kind"][kind]
        lines.append(f"| {kind} | {a['trials']} | {a['converged']} / {b['converged']} | "
                     f"{a['penetrations']} / {b['penetrations']} | "
                     f"{a['final_angle_median']:.2f} / {b['final_angle_median']:.2f} |")
    lines += [
        "",
        "Final angle between the fingertip line and the roll's axis, histogram over [0, π/2] in 10 bins:",
        "",
        f"- before: {w['initial_angle_histogram']}",
        f"- after, without collision limits: {wo['final_angle_histogram']}",
        f"- after, with collision limits: {w['final_angle_histogram']}",
        f"- without collision limits, each trial stopped at its first penetration (the paper's operator): "
        f"{wo['angle_if_stopped_histogram']}",
        "",
        f"Pairs that went below zero (trials): without limits {wo['penetrating_pairs']}; with limits "
        f"{w['penetrating_pairs'] or 'none'}.",
        "",
        "Figures: `towel_roll_fig7.png` (angles before/after), `towel_roll_fig8.png` (residuals averaged over "
        "the trials ending within 0.25 rad of π/2).",
        "",
        "## Against the paper",
        "",
        f"- Fig. 7b: the paper's peak at π/2 — here {half_pi_w} of {trials} trials end within 0.25 rad of π/2 "
        f"with collision limits ({half_pi_wo} without).",
        f"- The paper's failure (palm hitting the roll, trials stopped by the operator near 0.45 rad, starts with "
        f"one fingertip on top): without collision limits {wo['penetrations']} of {trials} trials penetrate "
        f"({wo['penetrations_object']} palm/link vs roll, {wo['penetrations_table']} vs the table); with them "
        f"{w['penetrations']}, min clearance {w['min_clearance'] * 1e3:.2f} mm.",
        f"- Where the paper's operator would have stopped the penetrating trials (their first penetrating step), "
        f"the fingertip line was at {_angle_range(wo)} rad from the axis (histogram above), against the paper's small "
        f"peak at 0.45 rad; the offending bodies were {wo['penetrating_pairs']} (trials), i.e. mostly a finger link "
        "sweeping over the rim as a fingertip slid from the top onto the side, and in fewer trials the palm.",
        "- Differences in set-up: a simulated floating gripper (no arm kinematics, no object motion, exact "
        "normals) instead of Dexter's WAM + Barrett hand with load cells; our trials are never stopped by an "
        "operator, so a penetration shows as a trial that went through the object rather than one that ended "
        "near 0.45 rad. Fig. 8's horizontal axis is controller steps here (the paper's 20 s ≈ 1000 steps).",
    ]
    return "\n".join(lines)


def _angle_range(run: dict[str, Any]) -> str:
    """'a to b' over the trials that penetrated, at their first penetrating step."""
    angles = [a for a, t in zip(run["angle_if_stopped_at_first_penetration"], run["per_trial"])
              if t["min_clearance_object"] < 0 or t["min_clearance_table"] < 0]
    return f"{min(angles):.2f} to {max(angles):.2f}" if angles else "(none)"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=TOWEL_ROLL_TRIALS)
    parser.add_argument("--seed", type=int, default=EXPERIMENT_SEED)
    parser.add_argument("--max-steps", type=int, default=GRIPPER_MAX_STEPS)
    parser.add_argument("--hand", choices=("gripper", "barrett"), default="gripper",
                        help="barrett: the Barrett-like hand, fingers 1+2 as one virtual finger (results towel_roll_barrett)")
    parser.add_argument("--restarts", type=int, default=BARRETT_RESTARTS,
                        help="barrett only: restarts per trial at reachable antipodal pairs (0: none)")
    args = parser.parse_args(argv)
    if args.hand == "barrett":
        return run_barrett(args)

    gripper = TwoFingerGripper()
    surface = towel_roll_surface(gripper)
    obstacle = ObjectObstacle(surface)
    starts, kinds = towel_roll_starts(gripper, surface, penetration_watcher(obstacle), args.trials, args.seed)
    summaries, problems = run_gripper_experiment(surface, gripper, obstacle, starts, kinds, args.max_steps, record=True,
                                                 progress=lambda line: print(line, flush=True))
    recorded = DATA_DIRECTORY / "step_problems.npz"
    save_problems(recorded, problems, meta={
        "source": "benchmarks/towel_roll.py (with collision limits)",
        "count": len(problems),
        "seed": args.seed,
        "note": "QPProblems of the gripper's step (n = 7) as solved, chosen across trials: collision rows "
                "binding, relaxed violated rows (phase 2), and steps with no row binding",
    })
    print(f"recorded {len(problems)} step problems to {recorded}")

    title = f"Towel roll, {args.trials} trials, approximate null-space law"
    plot_angles(summaries, RESULTS_DIRECTORY / "towel_roll_fig7.png", title)
    plot_residuals(summaries, RESULTS_DIRECTORY / "towel_roll_fig8.png", title)
    data = {
        "experiment": "towel roll (paper Section VII-B)",
        "object": surface.describe(),
        "object_model": "analytic Cylinder(0.05, 0.20, rho, center=(0, 0, 0.10)) and its FCL primitive",
        "hand": gripper.describe(),
        "law": GRIPPER_LAW,
        "trials": args.trials,
        "seed": args.seed,
        "max_steps": args.max_steps,
        "start_kinds": {kind: kinds.count(kind) for kind in sorted(set(kinds))},
        **summaries,
    }
    json_path, md_path = write_results("towel_roll", data,
                                       markdown(summaries, surface, gripper, args.trials, args.seed, args.max_steps))
    print(f"wrote {json_path} and {md_path.name}")
    return 0


# --------------------------------------------------------------------------- the Barrett-like hand


def barrett_markdown(summaries: dict[str, dict[str, Any]], surface: Any, hand: Any, trials: int, seed: int,
                     max_steps: int) -> str:
    """The gripper's report with this hand, plus its joint limits, couplings and real fingertips."""
    text = markdown(summaries, surface, hand, trials, seed, max_steps)
    text = text.replace("two-finger gripper (paper", "Barrett-like hand, virtual finger 1+2 vs 3 (paper", 1)
    text = text.replace("towel_roll_fig7.png", "towel_roll_barrett_fig7.png").replace(
        "towel_roll_fig8.png", "towel_roll_barrett_fig8.png")
    w, wo = summaries["with_limits"], summaries["without_limits"]
    lines = ["", "", "## The hand's joints", "",
             "| | without collision limits | with collision limits |", "|---|---|---|",
             f"| largest joint-range violation, any joint incl. coupled (rad) | {wo['joint_limit_violation']:.1e} | "
             f"{w['joint_limit_violation']:.1e} |",
             f"| largest coupling residual (rad) | {wo['coupling_residual']:.1e} | {w['coupling_residual']:.1e} |",
             f"| joint-limit rows binding (trials) | {wo['joint_binding'] or 'none'} | {w['joint_binding'] or 'none'} |",
             f"| real fingertips' final gap from the offset surface, median (m) | "
             f"{[round(v, 4) for v in wo['real_fingertip_gap']['median']]} | "
             f"{[round(v, 4) for v in w['real_fingertip_gap']['median']]} |",
             "", "The virtual finger's contact is the mean of fingertips 1 and 2; the law moves that mean, so each "
             "real fingertip may end off the surface by the gap above (positive: outside)."]
    return text + "\n".join(lines)


#: Restarts per Barrett trial (:func:`graspqp.refinement.refine_hand_with_restarts`).
BARRETT_RESTARTS = 3


def restart_note(summaries: dict[str, dict[str, Any]], restarts: int, seed: int) -> str:
    """The report's paragraph on the restarts (how many trials needed one, how they are counted)."""
    if not restarts:
        return "No restarts: every trial is one refinement from its start."
    w, wo = summaries["with_limits"], summaries["without_limits"]
    return (f"Restarts: each trial is `refine_hand_with_restarts` (at most {restarts} restarts, attempts of "
            f"{DEFAULT_ATTEMPT_STEPS} steps within the trial's budget): an attempt ending held_by_limit, stalled, "
            f"oscillating or diverging without progress re-places the hand at a reachable antipodal pair of the "
            f"roll (pool seeded by {seed}; on the analytic roll such a pair is itself an equilibrium, so a restarted "
            f"trial converges at once). Trials restarted: {wo['restarted_trials']} without collision limits, "
            f"{w['restarted_trials']} with them ({w['restarts_used']} restarts); each trial is counted once, with its "
            "final outcome, and its steps, trajectory and penetration check run through all its attempts.")


def run_barrett(args: argparse.Namespace) -> int:
    """The same experiment with the Barrett-like hand (:func:`graspqp.hands.barrett_hand`, two contacts),
    each trial restarted at most ``args.restarts`` times."""
    from graspqp.bench import run_hand_experiment
    from graspqp.hands import barrett_hand

    hand = barrett_hand(2)
    surface = towel_roll_surface(hand)
    obstacle = ObjectObstacle(surface)
    starts, kinds = towel_roll_starts(hand, surface, penetration_watcher(obstacle), args.trials, args.seed)
    summaries = run_hand_experiment(surface, hand, obstacle, starts, kinds, args.max_steps,
                                    progress=lambda line: print(line, flush=True), restarts=args.restarts,
                                    seed=args.seed)
    title = f"Towel roll, Barrett-like hand, {args.trials} trials, approximate null-space law"
    plot_angles(summaries, RESULTS_DIRECTORY / "towel_roll_barrett_fig7.png", title)
    plot_residuals(summaries, RESULTS_DIRECTORY / "towel_roll_barrett_fig8.png", title)
    data = {"experiment": "towel roll (paper Section VII-B), Barrett-like hand", "object": surface.describe(),
            "hand": hand.describe(), "law": GRIPPER_LAW, "trials": args.trials, "seed": args.seed,
            "max_steps": args.max_steps, "restarts": args.restarts, "start_kinds": {kind: kinds.count(kind) for kind in sorted(set(kinds))},
            **summaries}
    json_path, md_path = write_results("towel_roll_barrett", data, barrett_markdown(
        summaries, surface, hand, args.trials, args.seed, args.max_steps)
        + "\n\n" + restart_note(summaries, args.restarts, args.seed))
    print(f"wrote {json_path} and {md_path.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
