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

Run: ``python benchmarks/towel_roll.py`` (about a minute on 2 cores).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS, closure_fractions, closure_markdown, write_results  # noqa: E402

import graspqp as gq  # noqa: E402
from graspqp.hands import TwoFingerGripper  # noqa: E402
from graspqp.limits import CollisionLimit, JointLimit, ObjectObstacle, StepLimit, TablePlane  # noqa: E402
from graspqp.refinement import refine_batch, towel_roll_starts  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
RADIUS, HEIGHT = 0.05, 0.20
TRIALS = 58
NEAR_HALF_PI = 0.25  # trials ending within this of π/2 form the Fig. 8 average (rad)
SEED = 2010
MAX_STEPS = 1500
LAW = "approximate"


# --------------------------------------------------------------------------- set-up


def limit_sets(gripper: TwoFingerGripper, surface: gq.Surface, obstacle: ObjectObstacle) -> dict[str, list]:
    """The two runs' limits: the paper's controller (aperture + steps) and ours (+ collisions)."""
    step = StepLimit(length=0.2 * surface.characteristic_length, angle=0.2)
    collision = CollisionLimit([obstacle, TablePlane(0.0)])
    return {"without_limits": [JointLimit(), step], "with_limits": [JointLimit(), step, collision]}


def watcher_for(obstacle: ObjectObstacle) -> CollisionLimit:
    """The clearances that count as penetrations: palm/links vs the object, all bodies vs the table."""
    return CollisionLimit([obstacle, TablePlane(0.0)], safety_distance=0.0, detection_distance=1e-3)


# --------------------------------------------------------------------------- measurement


def fingertip_angle(points: np.ndarray, axis: np.ndarray = np.array([0.0, 0.0, 1.0])) -> float:
    """Angle in [0, π/2] between the line through two fingertips and ``axis``."""
    line = points[1] - points[0]
    return float(np.arccos(min(1.0, abs(float(line @ axis)) / float(np.linalg.norm(line)))))


#: Below this (m) a mesh clearance is recomputed on the mesh itself (see clearance_trace).
EXACT_BELOW = 0.003


def clearance_trace(gripper, watcher: CollisionLimit, configurations: np.ndarray) -> dict[str, Any]:
    """Per step: the smallest palm/link-to-object and any-body-to-table distance, and which
    bodies ever went below zero.

    Distances are exact for primitives and the table. For a mesh the convex pieces give a
    lower bound first (cheap); wherever it is below 3 mm the distance is recomputed on the
    mesh itself, so every negative value and every value under 3 mm is exact, and larger
    ones are lower bounds (which only matters for min_clearance above 3 mm).
    """
    object_min = np.empty(len(configurations))
    table_min = np.empty(len(configurations))
    offenders: set[str] = set()
    for i, q in enumerate(configurations):
        values = watcher.clearances(gripper, q, exact=False)
        low = [name for name, value in values.items() if value < EXACT_BELOW and not name.endswith("/table")]
        if low:
            exact = watcher.clearances(gripper, q, exact=True)
            values.update({name: exact[name] for name in low})
        object_min[i] = min(v for k, v in values.items() if not k.endswith("/table"))
        table_min[i] = min(v for k, v in values.items() if k.endswith("/table"))
        offenders.update(k for k, v in values.items() if v < 0)
    return {"object": object_min, "table": table_min, "offenders": offenders}


def padded(histories: Sequence[np.ndarray], length: int) -> np.ndarray:
    """(trials, length, 2) histories, each held at its final value after it stopped."""
    out = np.empty((len(histories), length, 2))
    for i, history in enumerate(histories):
        n = min(len(history), length)
        out[i, :n] = history[:n]
        out[i, n:] = history[n - 1]
    return out


def summarize(
    gripper, watcher, results: list[gq.RefineResult], initial_angles: Sequence[float], kinds: Sequence[str], wall: float,
    near_half_pi: bool = True,
) -> dict[str, Any]:
    """The numbers of one run (see the module docstring)."""
    traces = [clearance_trace(gripper, watcher, r.configuration) for r in results]
    object_min = np.array([t["object"].min() for t in traces])
    table_min = np.array([t["table"].min() for t in traces])
    penetrating = (object_min < 0) | (table_min < 0)
    final_angles = np.array([fingertip_angle(r.points) for r in results])
    # Where the paper's operator would have stopped a trial: its first penetrating step.
    stopped_angles = []
    for r, t in zip(results, traces):
        below = np.flatnonzero((t["object"] < 0) | (t["table"] < 0))
        stopped_angles.append(fingertip_angle(r.trajectory[below[0]]) if below.size else fingertip_angle(r.points))
    bodies: dict[str, int] = {}
    for t in traces:
        for name in t["offenders"]:
            bodies[name] = bodies.get(name, 0) + 1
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
    by_kind = {}
    for kind in sorted(set(kinds)):
        mask = np.array([k == kind for k in kinds])
        by_kind[kind] = {
            "trials": int(mask.sum()),
            "converged": int(converged[mask].sum()),
            "penetrations": int(penetrating[mask].sum()),
            "final_angle_median": float(np.median(final_angles[mask])),
        }
    selected = np.abs(final_angles - np.pi / 2) <= NEAR_HALF_PI if near_half_pi else np.ones(len(results), bool)
    length = int(max(steps)) + 1
    curves = padded([r.history for r in results], length)
    low_error = np.array([r.history[-1, 0] <= 1e-2 and r.history[-1, 1] <= 1e-2 for r in results])
    mean_sq = np.mean(curves[selected] ** 2, axis=0) if selected.any() else np.full((length, 2), np.nan)
    return {
        "trials": len(results),
        "converged": int(converged.sum()),
        "penetrations": int(penetrating.sum()),
        "min_clearance": float(min(object_min.min(), table_min.min())),
        "penetrations_object": int((object_min < 0).sum()),
        "penetrations_table": int((table_min < 0).sum()),
        "min_clearance_object": float(object_min.min()),
        "min_clearance_table": float(table_min.min()),
        "deepest_penetration": float(min(0.0, object_min.min(), table_min.min())),
        "statuses": statuses,
        "steps_median_converged": float(np.median(steps[converged])) if converged.any() else None,
        "steps_max": int(steps.max()),
        "trials_with_slack": int((slack_steps > 0).sum()),
        "max_slack": float(max(r.step_records.max_slack for r in results)),
        "trials_with_slack_over_0.1mm": int(sum(r.step_records.max_slack > 1e-4 for r in results)),
        "low_error": int(low_error.sum()),
        # Trials that did not converge with a limit (collision or joint) binding in their last 50 steps.
        "unconverged_held_by_a_limit": int(sum(
            (not r.converged) and any(labels for labels in r.step_records.binding[-50:]) for r in results)),
        "trials_with_collision_binding": int((binding_collision > 0).sum()),
        "collision_binding_steps_median": float(np.median(binding_collision)),
        "penetrating_pairs": bodies,
        "final_angle": final_angles.tolist(),
        "angle_if_stopped_at_first_penetration": stopped_angles,
        "angle_if_stopped_histogram": np.histogram(stopped_angles, bins=10, range=(0, np.pi / 2))[0].tolist(),
        "initial_angle": list(map(float, initial_angles)),
        "final_angle_within_0.25_of_half_pi": int(selected.sum()),
        "final_angle_histogram": np.histogram(final_angles, bins=10, range=(0, np.pi / 2))[0].tolist(),
        "initial_angle_histogram": np.histogram(initial_angles, bins=10, range=(0, np.pi / 2))[0].tolist(),
        "by_start_kind": by_kind,
        "mean_squared_residuals": {
            "trials_averaged": int(selected.sum()),
            "force_sq": mean_sq[:, 0].tolist(),
            "moment_sq": mean_sq[:, 1].tolist(),
        },
        "mean_residuals": {
            "trials_averaged": len(results),
            "force": curves[:, :, 0].mean(axis=0).tolist(),
            "moment": curves[:, :, 1].mean(axis=0).tolist(),
        },
        "mean_residuals_low_error": {
            "trials_averaged": int(low_error.sum()),
            "force": (curves[low_error, :, 0].mean(axis=0) if low_error.any() else np.full(length, np.nan)).tolist(),
            "moment": (curves[low_error, :, 1].mean(axis=0) if low_error.any() else np.full(length, np.nan)).tolist(),
        },
        "per_trial": [
            {"kind": k, "status": r.status, "steps": int(r.steps), "final_angle": float(a),
             "final_force": float(r.history[-1, 0]), "final_moment": float(r.history[-1, 1]),
             "min_clearance_object": float(o), "min_clearance_table": float(t),
             "max_slack": float(r.step_records.max_slack)}
            for k, r, a, o, t in zip(kinds, results, final_angles, object_min, table_min)
        ],
        "wall_seconds": wall,
        "seconds_per_grasp_step": wall / max(1, int(steps.sum())),
    }


def record_problems(results: list[gq.RefineResult], count: int = 48) -> list:
    """A spread of recorded step problems: binding-collision, relaxed, and free steps.

    Only steps that still move (‖Jᵀ Δx*‖∞ ≥ 1e-5, i.e. Δx* of 10 µm or more): at
    convergence the problems shrink to zero and any point near 0 solves them.
    """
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


# --------------------------------------------------------------------------- main


def run_experiment(
    surface, gripper, obstacle, starts: np.ndarray, kinds: Sequence[str], max_steps: int, record: bool = False,
    near_half_pi: bool = True,
) -> tuple[dict[str, dict[str, Any]], list]:
    """Both runs from the same starts; returns the summaries and (optionally) recorded problems."""
    watcher = watcher_for(obstacle)
    initial = [fingertip_angle(gripper.fingertips(q)) for q in starts]
    summaries: dict[str, dict[str, Any]] = {}
    problems: list = []
    for name, limits in limit_sets(gripper, surface, obstacle).items():
        started = time.perf_counter()
        results = refine_batch(surface, starts, LAW, hand=gripper, limits=limits, max_steps=max_steps,
                               record_problems=record and name == "with_limits", closure=None)
        wall = time.perf_counter() - started
        summaries[name] = summarize(gripper, watcher, results, initial, kinds, wall, near_half_pi)
        summaries[name]["force_closure_soft"] = closure_fractions(surface, results)
        if record and name == "with_limits":
            problems = record_problems(results)
        print(f"{name}: {summaries[name]['converged']}/{len(results)} converged, "
              f"{summaries[name]['penetrations']} penetrating trials, min clearance "
              f"{summaries[name]['min_clearance'] * 1e3:.2f} mm, {wall:.1f} s", flush=True)
    return summaries, problems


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
    parser.add_argument("--trials", type=int, default=TRIALS)
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--max-steps", type=int, default=MAX_STEPS)
    args = parser.parse_args(argv)

    gripper = TwoFingerGripper()
    surface = gq.Cylinder(RADIUS, HEIGHT, gripper.fingertip_radius, center=(0.0, 0.0, HEIGHT / 2))
    obstacle = ObjectObstacle(surface)
    starts, kinds = towel_roll_starts(gripper, surface, watcher_for(obstacle), args.trials, args.seed)
    summaries, problems = run_experiment(surface, gripper, obstacle, starts, kinds, args.max_steps, record=True)

    from graspqp.solvers.compare import save_problems

    save_problems(DATA / "step_problems.npz", problems, meta={
        "source": "benchmarks/towel_roll.py (with collision limits)",
        "count": len(problems),
        "seed": args.seed,
        "note": "QPProblems of the gripper's step (n = 7) as solved, chosen across trials: collision rows "
                "binding, relaxed violated rows (phase 2), and steps with no row binding",
    })
    print(f"recorded {len(problems)} step problems to {DATA / 'step_problems.npz'}")

    title = f"Towel roll, {args.trials} trials, approximate null-space law"
    plot_angles(summaries, RESULTS / "towel_roll_fig7.png", title)
    plot_residuals(summaries, RESULTS / "towel_roll_fig8.png", title)
    data = {
        "experiment": "towel roll (paper Section VII-B)",
        "object": surface.describe(),
        "object_model": "analytic Cylinder(0.05, 0.20, rho, center=(0, 0, 0.10)) and its FCL primitive",
        "hand": gripper.describe(),
        "law": LAW,
        "trials": args.trials,
        "seed": args.seed,
        "max_steps": args.max_steps,
        "start_kinds": {kind: kinds.count(kind) for kind in sorted(set(kinds))},
        **summaries,
    }
    write_results("towel_roll", data, markdown(summaries, surface, gripper, args.trials, args.seed, args.max_steps))
    print(f"wrote {RESULTS / 'towel_roll.json'} and .md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
