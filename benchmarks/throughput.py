"""Refined, closure-checked grasps per second per core, per object: free contacts and the gripper.

On the bundled mustard bottle and five YCB scans (none of the held-out objects), in one
process (one core): load the object as ``mesh-grasp refine`` does, then refine ``--free``
two-contact starts (``refine_batch`` in batches of 10) and ``--gripper`` collision-free gripper
starts (``gq.refine`` with the gripper, default limits and a table at the object's base), law
"exact", default settings, closure judged on every grasp (:func:`graspqp.bench.object_throughput`).
Reported per object and setting: grasps/s (wall and CPU), the converged and force-closure
fractions beside it, and grasps/s with the load included. Issue 11's goal: ≥ 20 verified
gripper grasps/s/core on a scan.

Writes ``benchmarks/results/throughput.json`` and ``.md``.
Run: ``python benchmarks/throughput.py`` (a few minutes on 2 idle cores; ``--quick`` for a smoke run).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from graspqp.bench import THROUGHPUT_LAW, THROUGHPUT_OBJECTS, THROUGHPUT_RADIUS, object_throughput, write_results

GOAL = 20.0  # verified gripper grasps per second per core (issue 11)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--free", type=int, default=20, help="free-contact trials per object (default 20)")
    parser.add_argument("--gripper", type=int, default=4, help="gripper trials per object (default 4)")
    parser.add_argument("--objects", nargs="+", default=list(THROUGHPUT_OBJECTS))
    parser.add_argument("--quick", action="store_true", help="2 objects, 10 free and 1 gripper trial")
    args = parser.parse_args(argv)
    if args.quick:
        args.objects, args.free, args.gripper = args.objects[:2], 10, 1
    import fcl  # noqa: F401  (imported before timing: a process pays this once, not per object)
    import trimesh  # noqa: F401

    begin = time.perf_counter()
    rows = [object_throughput(name, args.free, args.gripper) for name in args.objects]
    data = {"settings": {"law": THROUGHPUT_LAW, "fingertip_radius": THROUGHPUT_RADIUS, "free_trials": args.free,
                         "gripper_trials": args.gripper, "goal_gripper_grasps_per_second": GOAL},
            "objects": rows, "total_seconds": time.perf_counter() - begin}
    write_results("throughput", data, _markdown(data))
    return data


def _cells(row: dict[str, Any] | None) -> str:
    if row is None:
        return "| – | – | – | – | – |"
    return (f"| **{row['grasps_per_second']:.2f}** / {row['grasps_per_cpu_second']:.2f} | "
            f"{row['converged']}/{row['trials']} | {row['force_closure']}/{row['closure_judged']} | "
            f"{row['median_steps']:g} | {row['grasps_per_second_with_load']:.2f} |")


def _markdown(data: dict[str, Any]) -> str:
    settings = data["settings"]
    header = ("| object | faces | load (s) | cache | setting | grasps/s wall / CPU | converged | force closure | "
              "median steps | grasps/s with load |")
    rows = [header, "|---|---|---|---|---|---|---|---|---|---|"]
    for row in data["objects"]:
        lead = f"| {row['object']} | {row['faces']} | {row['load_seconds']:.3f} | {'warm' if row['table_cache_warm'] else 'cold'} "
        rows.append(lead + "| free " + _cells(row["free"]))
        rows.append("| | | | | gripper " + _cells(row["gripper"]))
    return f"""# Throughput: refined, closure-checked grasps per second per core

Law {settings['law']}, fingertip radius ρ = {settings['fingertip_radius']:g} m, default settings; per object
{settings['free_trials']} free-contact trials (two contacts, `refine_batch` in batches of 10) and
{settings['gripper_trials']} gripper trials (`gq.refine` with `TwoFingerGripper`, `default_limits` and a table at the
object's base and refine's default restarts, up to 3 at reachable antipodal pairs within the 2000-step budget,
as `mesh-grasp refine --hand gripper`); every grasp's force closure judged (μ = 0.5, soft contacts).
grasps/s = trials / (refinement + closure time), in one process (one core); CPU is the process's CPU time, which
other jobs on the cores do not inflate; "with load" adds `load_surface` and the starts. "cache": whether the disk
cache of offset tables already held the object. Goal (issue 11): ≥ {settings['goal_gripper_grasps_per_second']:g}
verified gripper grasps/s/core.

{chr(10).join(rows)}

Total wall time {data['total_seconds']:.0f} s.
"""


if __name__ == "__main__":
    main()
