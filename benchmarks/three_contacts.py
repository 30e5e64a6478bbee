"""Three-contact grasps with the Barrett-like hand on every bundled mesh.

For each mesh in ``meshes/`` standing on a table at its lowest point: ``--trials`` seeded
settled starts of :func:`graspqp.hands.barrett_hand` with three contacts (one per finger,
:func:`graspqp.refinement.model_starts.settled_starts`: the hand dropped around the object
from above, its fingertips pulled onto the offset surface under its limits), refined by the
exact null-space law (``--law``) under the hand's default limits (joints, steps, collisions with
the object and the table), each trial with at most ``--restarts`` restarts
(:func:`graspqp.refinement.refine_hand_with_restarts`: an attempt of ``--attempt-steps`` that ends
held by a limit without progress re-places the hand at a new start of the restart pool, all within the
trial's ``--max-steps``; a trial is counted once, with its final outcome). The pool: settled starts of
the seed stream [seed, 7919] moved onto the free-contact equilibrium their fingertips converge to
wherever the hand can be placed there clear of the object and the table
(:func:`graspqp.refinement.equilibrium_starts.equilibrium_starts`: IK, else driven under the
limits); how many were is reported, with why the others were not. A wider survey
(:func:`graspqp.refinement.equilibrium_reach.equilibrium_reach`, ``--reach-draws`` free grasps
sampled anywhere on the mesh) says whether the mesh has a three-contact equilibrium the hand can
reach at all, and how close to the safety distances it came on the others. Reported per mesh: trials converged (‖f‖, ‖m‖/L ≤ 1e-4, fingertips
touching), force closure of the final grasps with hard contacts (μ = 0.5, 8 edges) and
their ε, the same law on free contacts from the starts' fingertips (what the hand costs), penetrations along whole trajectories (palm/links vs the scan, any body vs the
table), joint-range violations and the binding joint limits (:mod:`graspqp.bench.hand_runs`).
Writes ``benchmarks/results/three_contacts.md`` and ``.json``.

Run: ``python benchmarks/three_contacts.py`` (several minutes on 2 cores; ``--trials 3`` for a quick look).
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Sequence

import numpy as np

import graspqp as gq
from graspqp.bench import clearance_trace, hand_run_fields, penetration_watcher, write_results
from graspqp.closure import ClosureSettings
from graspqp.hands import barrett_hand
from graspqp.limits import ObjectObstacle, default_limits
from graspqp.refinement import refine_hand_with_restarts, settled_starts
from graspqp.refinement.equilibrium_reach import equilibrium_reach
from graspqp.refinement.equilibrium_starts import equilibrium_starts
from graspqp.refinement.hand_escapes import DEFAULT_ATTEMPT_STEPS, RESTART_STREAM
from graspqp.refinement.starts import object_base_height

HARD = ClosureSettings(mu=0.5, contact="hard", edges=8)


def _limit_kind(label: str) -> str:
    """'collision:f1_distal/object:p7:c3' → 'distal/object'; 'joint:f3_flex:min' → 'joint flex:min'."""
    parts = label.split(":")
    if parts[0] == "joint" and len(parts) == 3:
        return f"joint {parts[1].split('_', 1)[-1]}:{parts[2]}"
    if parts[0] == "collision" and len(parts) > 1 and parts[1].count("/") == 1:
        body, other = parts[1].split("/")
        return f"{body.split('_', 1)[-1]}/{other}"
    return label


def reach_fields(surface: Any, hand: Any, trials: int, seed: int, table: float, restarts: int,
                 reach_draws: int) -> dict[str, Any]:
    """What the restart pool placed on free equilibria, and the wider reach survey (module docstring)."""
    pool = equilibrium_starts(surface, hand, restarts * trials, [seed, RESTART_STREAM], table_height=table) \
        if restarts * trials else None
    survey = equilibrium_reach(surface, hand, reach_draws, seed, table_height=table) if reach_draws else None
    return {
        "pool_size": 0 if pool is None else len(pool.configurations),
        "pool_placed": 0 if pool is None else pool.placed,
        "pool_equilibria": 0 if pool is None else pool.equilibria,
        "pool_above_table": 0 if pool is None else pool.above_table,
        "pool_reasons": [] if pool is None else list(pool.reasons),
        "reach": None if survey is None else {
            "draws": survey.draws, "equilibria": survey.equilibria, "above_table": survey.above_table,
            "placed": survey.placed, "best_slack": list(survey.best_slack)},
    }


def run_mesh(name: str, hand: Any, trials: int, seed: int, max_steps: int, law: str, restarts: int = 0,
             attempt_steps: int = DEFAULT_ATTEMPT_STEPS, reach_draws: int = 0) -> dict[str, Any]:
    """One mesh: starts, refinement (with restarts), its numbers, and the reach of its free equilibria."""
    surface = gq.load_surface(name, fingertip_radius=hand.fingertip_radius)
    table = object_base_height(surface)
    shifted = table != 0.0
    began = time.perf_counter()
    starts = settled_starts(surface, hand, trials, seed, table_height=table)
    limits = default_limits(hand, surface, table_height=table)
    results = refine_hand_with_restarts(surface, starts, law, hand=hand, limits=limits, table_height=table,
                                        max_steps=max_steps, restarts=restarts, seed=seed, attempt_steps=attempt_steps,
                                        closure=HARD)
    # The same law on free-floating contacts from the settled starts' fingertips: what the hand costs.
    free = gq.refine_batch(surface, hand.fingertips(starts), law, max_steps=max_steps, closure=HARD)
    wall = time.perf_counter() - began
    watcher = penetration_watcher(ObjectObstacle(surface))
    if shifted:  # penetration_watcher's table is at z = 0
        from graspqp.limits import CollisionLimit, TablePlane

        watcher = CollisionLimit([watcher.obstacles[0], TablePlane(table)], safety_distance=0.0, detection_distance=1e-3)
    traces = [clearance_trace(hand, watcher, r.configuration) for r in results]
    converged = [r.converged for r in results]
    closed = [bool(r.closure is not None and r.closure.is_force_closure) for r in results]
    epsilon = [float(r.quality.epsilon) for r, c in zip(results, closed) if c and r.quality is not None]
    statuses: dict[str, int] = {}
    held_by: dict[str, int] = {}  # the body kind of each limit holding a trial's end: what the hand is stuck on
    for r in results:
        statuses[r.status] = statuses.get(r.status, 0) + 1
        for kind in sorted({_limit_kind(label) for label in r.outcome.held_by}):
            held_by[kind] = held_by.get(kind, 0) + 1
    return {
        "surface": surface.describe(), "table_height": table, "trials": trials,
        "converged": int(np.sum(converged)),
        "force_closure_hard": int(np.sum(closed)),
        "converged_and_force_closure_hard": int(np.sum(np.array(converged) & np.array(closed))),
        "epsilon_median": float(np.median(epsilon)) if epsilon else None,
        "penetrations_object": int(sum(t["object"].min() < 0 for t in traces)),
        "penetrations_table": int(sum(t["table"].min() < 0 for t in traces)),
        "min_clearance": float(min(min(t["object"].min(), t["table"].min()) for t in traces)),
        "penetrating_pairs": sorted({name for t in traces for name in t["offenders"]}),
        "penetration_first_steps": [int(np.flatnonzero((t["object"] < 0) | (t["table"] < 0))[0]) for t in traces
                                    if (t["object"].min() < 0) or (t["table"].min() < 0)],
        "statuses": statuses, "held_by": held_by,
        "steps_median": float(np.median([r.steps for r in results])),
        "low_error": int(sum(r.history[-1, 0] <= 1e-2 and r.history[-1, 1] <= 1e-2 for r in results)),
        "free_contacts_converged": int(sum(r.converged for r in free)),
        "free_contacts_force_closure_hard": int(sum(bool(r.closure is not None and r.closure.is_force_closure)
                                                    for r in free)),
        "wall_seconds": wall,
        "restarts": restarts, "attempt_steps": attempt_steps,
        **hand_run_fields(hand, surface, results),
        **reach_fields(surface, hand, trials, seed, table, restarts, reach_draws),
    }


#: What the diagnostics of issue 13 found (session 5), printed under the table.
NOTES = """## Notes (diagnostics, session 5)

- Free contacts: with three contacts the two-contact crease treatment held the contacts in the
  scans' micro-pockets, where they stay put, until the law's displacement was zero (bleach_cleanser:
  all three held, ‖f‖ = 0.17, a stall, then 12 escapes). Three free contacts are no longer held
  (`graspqp.refinement.crease_contacts.FREE_CREASE_CONTACTS`), nor stalled as shaking
  (`ProgressTrust.shaking_contacts`): on 10 settled starts per mesh (800 steps) 16/50 → 35/50 converged.
- bleach_cleanser: every free three-contact equilibrium found (8 of 10 starts, 800 steps) has its
  contacts at z = 6–14 mm, on the base's bevel, where a fingertip sphere (ρ = 12.5 mm) meets the table.
  From 25 to 225 mm the sides taper (median n_z = +0.04 … +0.17 per 25 mm band, 1–18 % of the side
  points with n_z < −0.02), so Σ n̂_z = 0 needs a contact at the base or at the top (the handle); the
  hand, coming from above, ends with its palm and knuckles held on the top (p7), Φ ≈ 0.25.
- cracker_box, mug: the hand ends near the free equilibrium's family (one contact on a face, two on edge
  cylinders; the mug's three at 120°, Φ down to 0.05) with the distal links at the 2 mm link safety
  distance: the distal box ends one fingertip radius behind the tip centre, so a finger leaning by
  ~0.1 rad brings it to the wall. Trials whose fingers enter the mug's opening end at Φ ≈ 1.
- Placement on three contacts (`graspqp.hands.contact_placement.place_on_points`: damped least-squares
  IK on the fingertip Jacobians, 6 assignments × 3 joint starts plus the settled start, then a slide along
  the hand's one-dimensional null space; else driven there by step QPs under the limits) reached the
  targets (1e-4 m) from most starts on every pool equilibrium above the table; what fails is clearance.
  mustard_bottle: the pool put the hand on 6 of its 9 starts' equilibria; the 2 trials held at 375 steps
  converged after one restart each (3/3, was 2/3 with settled restarts). bleach_cleanser: 3 of 5 pool
  equilibria have a fingertip below the table (the base bevel), the other 2 end 13–20 mm short when
  driven under the limits; no survey equilibrium is above the table. cracker_box: every IK pose on the 4
  pool equilibria collides and the driven hand stops 2.1–12 mm short, held by its limits; on the survey's
  equilibria the best pose has s = −33 mm. mug: 1 pool and 1 survey equilibrium above the table, best pose s = −2.1
  mm (a distal link touching the wall). So for this hand (distal boxes ending one fingertip radius behind
  the tip centre, links kept 2 mm clear) none of the bleach_cleanser, cracker_box or mug equilibria that
  were found (9 from where the hand reaches + 12 from anywhere, per mesh) can be held; the target
  (≥ 90 %) is not met on those three meshes and they stay in the count."""


def markdown(report: dict[str, Any]) -> str:
    lines = [
        "# Three-contact grasps, Barrett-like hand, bundled meshes",
        "",
        f"Hand: `{report['hand']}`; {report['law']} law; {report['trials']} settled starts per mesh (seed {report['seed']}), "
        f"budget {report['max_steps']} steps per trial, at most {report['restarts']} restarts (attempts of "
        f"{report['attempt_steps']} steps; a restart re-places the hand at a start of the restart pool: a settled start "
        f"of the seed stream [{report['seed']}, 7919] moved onto the free-contact equilibrium its fingertips converge to "
        "where the hand can be placed there, see below; a trial counts once, with its final outcome); default limits (joints, steps, collisions with the scan and the table at "
        "the object's base). Force closure with hard contacts, μ = 0.5, 8 edges.",
        "",
        "| mesh | converged | low error (1e-2) | force closure (hard) | both | ε median | free contacts: converged / "
        "force closure | penetrating trials (object / table) | min clearance (mm) | joint-range violation (rad) | "
        "joint limits binding (trials) | restarted trials (restarts) | median steps | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in report["meshes"].items():
        eps = "-" if r["epsilon_median"] is None else f"{r['epsilon_median']:.3f}"
        lines.append(f"| {name} | {r['converged']}/{r['trials']} | {r['low_error']}/{r['trials']} | "
                     f"{r['force_closure_hard']}/{r['trials']} | "
                     f"{r['converged_and_force_closure_hard']}/{r['trials']} | {eps} | {r['free_contacts_converged']} / "
                     f"{r['free_contacts_force_closure_hard']} | {r['penetrations_object']} / "
                     f"{r['penetrations_table']} | {r['min_clearance'] * 1e3:.2f} | {r['joint_limit_violation']:.1e} | "
                     f"{r['joint_binding'] or 'none'} | {r['restarted_trials']} ({r['restarts_used']}) | "
                     f"{r['steps_median']:.0f} | {r['wall_seconds']:.0f} |")
    total = sum(r["trials"] for r in report["meshes"].values())
    both = sum(r["converged_and_force_closure_hard"] for r in report["meshes"].values())
    lines += ["", "Pairs below zero (first step of each penetrating trial): " + "; ".join(
        f"{name} {r['penetrating_pairs']} at {r['penetration_first_steps']}" for name, r in report["meshes"].items()
        if r["penetrating_pairs"]) if any(r["penetrating_pairs"] for r in report["meshes"].values()) else
        "No pair went below zero."]
    lines += ["", f"All meshes: {both}/{total} trials converged in force closure with hard contacts.",
              "", "Statuses: " + "; ".join(f"{name} {r['statuses']}" for name, r in report["meshes"].items()),
              "", "Limits holding the trials that ended held_by_limit (trials per body pair or joint): " + "; ".join(
                  f"{name} {r['held_by']}" for name, r in report["meshes"].items() if r["held_by"]), ""]
    lines += reach_table(report) + ["", NOTES]
    return "\n".join(lines)


def reach_table(report: dict[str, Any]) -> list[str]:
    """The restart pool's placements and the reach survey, one row per mesh."""
    lines = ["## Reachable free equilibria", "",
             f"Restart pool: {report['restarts']} × {report['trials']} settled starts per mesh; survey: "
             f"{report['reach_draws']} free grasps sampled anywhere per mesh. Slack s = min (d − d_safe) over body/obstacle "
             "pairs (links: d_safe = 2 mm, palm 5 mm); s ≥ 0 places the hand.", "",
             "| mesh | pool: placed / above table / converged free / starts | survey: placed / above table / converged / "
             "draws | survey: best s of the unplaced (mm) |", "|---|---|---|---|"]
    for name, r in report["meshes"].items():
        reach = r.get("reach")
        survey = "-" if reach is None else (f"{reach['placed']} / {reach['above_table']} / {reach['equilibria']} / "
                                            f"{reach['draws']}")
        slack = "-" if not reach or not reach["best_slack"] else ", ".join(
            f"{v * 1e3:.1f}" if np.isfinite(v) else "no pose" for v in sorted(reach["best_slack"], reverse=True))
        lines.append(f"| {name} | {r['pool_placed']} / {r['pool_above_table']} / {r['pool_equilibria']} / "
                     f"{r['pool_size']} | {survey} | {slack} |")
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-steps", type=int, default=1500)
    parser.add_argument("--meshes", nargs="*", default=None, help="bundled mesh names (default: all)")
    parser.add_argument("--law", default="exact", help="null-space law (default exact)")
    parser.add_argument("--restarts", type=int, default=3, help="restarts per trial at new settled starts (0: none)")
    parser.add_argument("--attempt-steps", type=int, default=DEFAULT_ATTEMPT_STEPS, help="iterations per attempt")
    parser.add_argument("--reach-draws", type=int, default=12,
                        help="free grasps of the survey of reachable equilibria per mesh (0: none)")
    args = parser.parse_args(argv)
    hand = barrett_hand(3)
    report: dict[str, Any] = {"hand": hand.describe(), "law": args.law, "trials": args.trials, "seed": args.seed,
                              "max_steps": args.max_steps, "restarts": args.restarts,
                              "attempt_steps": args.attempt_steps, "reach_draws": args.reach_draws, "meshes": {}}
    for name in args.meshes or sorted(gq.bundled_meshes()):
        report["meshes"][name] = entry = run_mesh(name, hand, args.trials, args.seed, args.max_steps, args.law,
                                                  args.restarts, args.attempt_steps, args.reach_draws)
        print(f"{name}: {entry['converged']}/{args.trials} converged, {entry['converged_and_force_closure_hard']} in "
              f"hard force closure, penetrations {entry['penetrations_object']}/{entry['penetrations_table']}, "
              f"{entry['wall_seconds']:.0f} s", flush=True)
    json_path, md_path = write_results("three_contacts", report, markdown(report))
    print(f"wrote {json_path} and {md_path.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
