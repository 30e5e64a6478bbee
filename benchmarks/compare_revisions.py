"""Before/after timings of two source trees, measured in one run (issue 8: "timings within noise").

Runs the ``perf_step`` and ``perf_core`` measurements of two graspqp source trees in
alternating subprocesses — ``PYTHONPATH`` and the working directory pointing at each tree in
turn, the order swapped every round (old, new, new, old, ...) so drift in the machine's load
falls on both — and reports, per quantity, the median over rounds for each tree and the ratio
new/old of those medians, with the range of the per-round (adjacent runs) ratios as a measure
of the noise. Measured per subprocess, with each tree's own code:

* the whole gripper step on 120 towel-roll configurations (with collision limits, and with
  joint and step limits only): sense, build, checked solve of a fresh problem, integrate,
  whole (``perf_step``'s :func:`~graspqp.bench.whole_step_timings`);
* daqp on the 48 recorded step problems: solve, build+solve, checked call
  (:func:`~graspqp.bench.measure_backend`);
* one law evaluation, B = 1 and per grasp in a batch of 100, per law
  (:func:`~graspqp.bench.law_evaluation`);
* Experiment 1, 100 starts x 3 laws through ``refine_batch`` with its defaults (closure
  judged), wall and CPU time, median of 7 (``perf_core``'s loop, without the naive baseline);

and, in its own interleaved loop, the wall and CPU time of ``mesh-grasp --help``
(``python -m graspqp.app.cli --help``; ``python -m graspqp.cli --help`` in a tree without
``graspqp/app``). A tree laid out before the redesign (no ``graspqp.bench`` package) is
measured through its own ``benchmarks/perf_step.py`` and ``perf_core.py`` functions, which
are the same measurements before they moved into ``graspqp.bench``.

and the free-contact steps of issue 11 (:func:`free_contact_times`: ``gq.refine`` B = 1 and
``refine_batch`` B = 100 on the ellipsoid, the mustard bottle's load + first step and its
free-contact trial-steps). ``--parts free`` measures only Experiment 1, the laws, those and ``--help``.

Writes ``benchmarks/results/redesign_timings.json`` and ``.md`` (``--output NAME``: ``NAME.json``/``.md``).
CPU times are given where the wall time is at the mercy of other jobs on the cores.
Run (from the repository root; the old tree a plain export, e.g.
``mkdir /tmp/old && git archive 7c35fb0 | tar -x -C /tmp/old``)::

    python benchmarks/compare_revisions.py /tmp/old --rounds 5

(about 40 s per subprocess on 2 idle cores; ``--quick`` for a smoke run).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Sequence

HERE = Path(__file__).resolve()
PROBE_FLAG = "--probe"

#: (key, label) of each reported quantity, in table order.
QUANTITIES = [
    ("step_collision.whole", "whole gripper step, with collision limits"),
    ("step_collision.sense", "  sense (query + residuals + law)"),
    ("step_collision.build", "  build (Jacobian + limits + QP)"),
    ("step_collision.solve", "  checked solve, fresh problem"),
    ("step_collision.integrate", "  integrate"),
    ("step_plain.whole", "whole gripper step, joint and step limits only"),
    ("step_plain.build", "  build"),
    ("daqp.solve", "daqp solve (48 recorded step QPs)"),
    ("daqp.build_solve", "daqp build+solve"),
    ("daqp.checked", "daqp checked call"),
    *[(f"law.{law}.single", f"law evaluation B = 1, {law}") for law in
      ("force", "moment", "exact", "approximate", "switching")],
    *[(f"law.{law}.batch", f"law evaluation per grasp, B = 100, {law}") for law in
      ("force", "moment", "exact", "approximate", "switching")],
    ("law.residuals_only", "residuals alone, B = 1"),
    ("experiment1.wall", "Experiment 1 wall time (100 starts x 3 laws)"),
    ("experiment1.cpu", "Experiment 1 CPU time"),
    ("free.single", "free-contact step, gq.refine B = 1 (ellipsoid, exact, CPU per step)"),
    ("free.batch", "free-contact trial-step, refine_batch B = 100 (ellipsoid, exact, CPU)"),
    ("mesh.first_step", "mustard bottle: load_surface + first refine step (in the probe, wall)"),
    ("mesh.free_step", "mustard bottle: free-contact trial-step, batch of 10 (exact, CPU)"),
    ("cli_help.wall", "mesh-grasp --help wall time"),
    ("cli_help.cpu", "mesh-grasp --help CPU time (user + sys)"),
]


# --------------------------------------------------------------------------- the probe (in a subprocess)


def _probe_functions(tree: Path) -> dict[str, Any]:
    """The measurement functions of the tree on ``sys.path``: graspqp.bench, or the old scripts."""
    try:
        import graspqp.bench as bench

        if hasattr(bench, "whole_step_timings"):
            return {"load_problems": bench.load_problems, "references": bench.daqp_references,
                    "measure_backend": bench.measure_backend, "configurations": bench.towel_roll_configurations,
                    "whole_step_timings": bench.whole_step_timings, "law_evaluation": bench.law_evaluation}
    except ImportError:
        pass
    # Before the redesign the measurements lived in the benchmark scripts themselves.
    sys.path.insert(0, str(tree / "benchmarks"))
    import perf_core  # type: ignore[import-not-found]
    import perf_step  # type: ignore[import-not-found]
    from graspqp.solvers.compare import load_problems, measure_backend

    return {"load_problems": load_problems, "references": perf_step.references, "measure_backend": measure_backend,
            "configurations": lambda count: _old_configurations(perf_step, count),
            "whole_step_timings": perf_step.whole_step_timings, "law_evaluation": perf_core.law_evaluation}


def _old_configurations(perf_step: Any, count: int) -> tuple[Any, Any, dict[str, list], Any]:
    """What the old ``perf_step.main`` inlined: 12 towel-roll trials, ``count`` configurations drawn from them."""
    import numpy as np

    gripper = perf_step.TwoFingerGripper()
    surface = perf_step.gq.Cylinder(perf_step.RADIUS, perf_step.HEIGHT, gripper.fingertip_radius,
                                    center=(0.0, 0.0, perf_step.HEIGHT / 2))
    obstacle = perf_step.ObjectObstacle(surface)
    starts, _ = perf_step.towel_roll_starts(gripper, surface, perf_step.watcher_for(obstacle), 12, 2010)
    sets = perf_step.limit_sets(gripper, surface, obstacle)
    results = perf_step.refine_hand_batch(surface, gripper, starts, "approximate", limits=sets["with_limits"],
                                          max_steps=1500)
    configurations = np.concatenate([r.configuration[:-1] for r in results])
    rng = np.random.default_rng(0)
    chosen = configurations[np.sort(rng.choice(len(configurations), size=min(count, len(configurations)),
                                               replace=False))]
    return surface, gripper, sets, chosen


def experiment1_times(repeats: int) -> dict[str, float]:
    """Median wall and CPU seconds of Experiment 1 (100 starts x 3 laws, ``refine_batch`` with its defaults).

    The loop of ``perf_core``'s Experiment 1 timing, written here with the names both trees
    export, so that the CPU time (``time.process_time``: less sensitive to other jobs on the
    cores than the wall time) is measured too.
    """
    import graspqp as gq

    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    starts = surface.sample(200, rng=0).reshape(100, 2, 3)
    laws = [gq.ExactNullSpace(), gq.ApproximateNullSpace(0.01), gq.Switching(0.1)]
    gq.refine_batch(surface, starts[:2], laws[0])  # imports and first-call set-up outside the timing
    walls, cpus = [], []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        for law in laws:
            gq.refine_batch(surface, starts, law)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return {"experiment1.wall": statistics.median(walls), "experiment1.cpu": statistics.median(cpus)}


def free_contact_times() -> dict[str, float]:
    """CPU seconds per step of free-contact refinement: ellipsoid B = 1 and B = 100, mustard bottle batch of 10;
    and the wall time of loading the mustard bottle and taking its first step (public names of both trees)."""
    import graspqp as gq

    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    starts = surface.sample(200, rng=0).reshape(100, 2, 3)
    gq.refine(surface, starts[0], "exact", closure=None)  # first-call set-up outside the timing
    cpu = time.process_time()
    steps = sum(gq.refine(surface, start, "exact", closure=None).steps for start in starts[:10])
    single = (time.process_time() - cpu) / steps
    cpu = time.process_time()
    steps = sum(result.steps for result in gq.refine_batch(surface, starts, "exact", closure=None))
    batch = (time.process_time() - cpu) / steps
    import fcl  # noqa: F401
    import trimesh  # noqa: F401

    wall = time.perf_counter()
    mesh = gq.load_surface("mustard_bottle", 0.01)
    mesh_starts = mesh.sample(20, rng=0).reshape(10, 2, 3)
    gq.refine(mesh, mesh_starts[0], "exact", max_steps=1, closure=None)
    first = time.perf_counter() - wall
    cpu = time.process_time()
    steps = sum(result.steps for result in gq.refine_batch(mesh, mesh_starts, "exact", closure=None))
    return {"free.single": single, "free.batch": batch, "mesh.first_step": first,
            "mesh.free_step": (time.process_time() - cpu) / steps}


def probe(tree: Path, configurations: int, step_repeats: int, law_repeats: int, experiment_repeats: int,
          parts: str = "all") -> dict[str, Any]:
    """One tree's timings (seconds) and the checks that both trees timed the same work.

    ``parts`` "free" times only Experiment 1, the law evaluations and :func:`free_contact_times`.
    """
    import numpy as np

    import graspqp

    if not Path(graspqp.__file__).resolve().is_relative_to(tree):
        raise RuntimeError(f"graspqp imported from {graspqp.__file__}, not from {tree}")
    f = _probe_functions(tree)
    load_start = os.getloadavg()
    if parts == "free":
        laws = f["law_evaluation"](law_repeats)
        values = {**experiment1_times(experiment_repeats), **free_contact_times(),
                  "law.residuals_only": laws["residuals_only_single_us"] * 1e-6}
        for law, entry in laws.items():
            if isinstance(entry, dict):
                values[f"law.{law}.single"] = entry["single_us"] * 1e-6
                values[f"law.{law}.batch"] = entry["per_grasp_in_batch_of_100_us"] * 1e-6
        return {"values": values, "checks": {"configurations": 0, "configurations_digest": "-", "daqp_passed": "-"},
                "load_average": [load_start, os.getloadavg()]}
    problems, _ = f["load_problems"](tree / "benchmarks" / "data" / "step_problems.npz")
    daqp = f["measure_backend"]("daqp", problems, repeats=15, references=f["references"](problems)).to_dict()
    surface, gripper, sets, chosen = f["configurations"](configurations)
    steps = {key: f["whole_step_timings"](surface, gripper, sets[name], chosen, step_repeats)
             for key, name in (("step_collision", "with_limits"), ("step_plain", "without_limits"))}
    laws = f["law_evaluation"](law_repeats)
    experiment = experiment1_times(experiment_repeats)
    values = {f"{key}.{part}": seconds for key, timings in steps.items() for part, seconds in timings.items()}
    values.update({"daqp.solve": daqp["solve_median"], "daqp.build_solve": daqp["build_solve_median"],
                   "daqp.checked": daqp["checked_median"], **experiment, **free_contact_times(),
                   "law.residuals_only": laws["residuals_only_single_us"] * 1e-6})
    for law, entry in laws.items():
        if isinstance(entry, dict):
            values[f"law.{law}.single"] = entry["single_us"] * 1e-6
            values[f"law.{law}.batch"] = entry["per_grasp_in_batch_of_100_us"] * 1e-6
    checks = {"configurations": int(len(chosen)),
              "configurations_digest": hashlib.sha256(np.round(chosen, 9).tobytes()).hexdigest()[:16],
              "daqp_passed": f"{daqp['passed']}/{daqp['problems']}"}
    return {"values": values, "checks": checks, "load_average": [load_start, os.getloadavg()]}


# --------------------------------------------------------------------------- the driver


def cli_module(tree: Path) -> str:
    """The module behind ``mesh-grasp`` in ``tree``."""
    return "graspqp.app.cli" if (tree / "graspqp" / "app" / "cli.py").exists() else "graspqp.cli"


def tree_env(tree: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(tree)}


def run_probe(tree: Path, args: argparse.Namespace) -> dict[str, Any]:
    """Run :func:`probe` for ``tree`` in a fresh interpreter; its last stdout line is the JSON answer."""
    command = [sys.executable, str(HERE), PROBE_FLAG, str(tree), str(args.configurations), str(args.step_repeats),
               str(args.law_repeats), str(args.experiment_repeats), args.parts]
    done = subprocess.run(command, cwd=tree, env=tree_env(tree), capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"probe of {tree} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def help_times(trees: Sequence[Path], runs: int) -> list[dict[str, list[float]]]:
    """Wall and CPU (user + sys) seconds of ``python -m <cli> --help`` per tree, interleaved run by run."""
    times: list[dict[str, list[float]]] = [{"wall": [], "cpu": []} for _ in trees]
    for _ in range(runs):
        for index, tree in enumerate(trees):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            begin = time.perf_counter()
            subprocess.run([sys.executable, "-m", cli_module(tree), "--help"], cwd=tree, env=tree_env(tree),
                           stdout=subprocess.DEVNULL, check=True)
            times[index]["wall"].append(time.perf_counter() - begin)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            times[index]["cpu"].append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return times


def measure(old: Path, new: Path, args: argparse.Namespace) -> dict[str, Any]:
    """Alternate the probes of both trees over ``args.rounds`` rounds, then the ``--help`` loop."""
    runs: dict[str, list[dict[str, Any]]] = {"old": [], "new": []}
    for round_index in range(args.rounds):
        order = (("old", old), ("new", new)) if round_index % 2 == 0 else (("new", new), ("old", old))
        for label, tree in order:
            runs[label].append(run_probe(tree, args))
            values = runs[label][-1]["values"]
            print(f"round {round_index + 1}/{args.rounds} {label}: Experiment 1 {values['experiment1.cpu']:.2f} s CPU, "
                  f"load {os.getloadavg()[0]:.2f}", flush=True)
    old_help, new_help = help_times([old, new], args.help_runs)
    return {"runs": runs, "cli_help_seconds": {"old": old_help, "new": new_help}}


def summarize(measured: dict[str, Any]) -> list[dict[str, Any]]:
    """Per quantity: the median over rounds of each tree, new/old, and the range of per-round ratios."""
    runs, helps = measured["runs"], measured["cli_help_seconds"]
    rows = []
    for key, label in QUANTITIES:
        if not key.startswith("cli_help.") and key not in runs["old"][0]["values"]:
            continue  # not measured with this --parts
        if key.startswith("cli_help."):
            part = key.split(".")[1]
            old_values, new_values = helps["old"][part], helps["new"][part]
        else:
            old_values = [run["values"][key] for run in runs["old"]]
            new_values = [run["values"][key] for run in runs["new"]]
        paired = [n / o for o, n in zip(old_values, new_values)]
        old_median, new_median = statistics.median(old_values), statistics.median(new_values)
        rows.append({"quantity": key, "label": label, "old_median_s": old_median, "new_median_s": new_median,
                     "ratio_new_over_old": new_median / old_median, "paired_ratio_min": min(paired),
                     "paired_ratio_max": max(paired), "samples": len(old_values)})
    return rows


def markdown(rows: Sequence[dict[str, Any]], data: dict[str, Any]) -> str:
    def show(seconds: float) -> str:
        if seconds >= 0.1:
            return f"{seconds:.2f} s"
        return f"{seconds * 1e6:.2f} µs" if seconds < 10e-6 else f"{seconds * 1e6:,.1f} µs"

    lines = [f"# {data['title']}", "",
             f"Old tree `{data['old_tree']}` ({data['old_label']}), new tree `{data['new_tree']}` ({data['new_label']}); "
             f"{data['rounds']} rounds of alternating subprocesses (order swapped every round), `--help` "
             f"{data['help_runs']} runs each, interleaved. Ratio = median(new) / median(old); the range is that of "
             "the per-round ratios of adjacent runs (the noise). Absolute times are inflated by the shared machine; "
             "read the ratios.", "",
             "| quantity | old (median) | new (median) | new/old | per-round range |", "|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row['label'].strip()} | {show(row['old_median_s'])} | {show(row['new_median_s'])} | "
                     f"**{row['ratio_new_over_old']:.2f}** | {row['paired_ratio_min']:.2f}-{row['paired_ratio_max']:.2f} |")
    checks = data["checks"]
    loads = data["load_average_per_probe"]
    lines += ["", f"Same work timed in both trees: configurations {checks['old'][0]['configurations']} and "
              f"{checks['new'][0]['configurations']}, digests old {sorted({c['configurations_digest'] for c in checks['old']})} "
              f"new {sorted({c['configurations_digest'] for c in checks['new']})}; daqp re-check passed "
              f"old {checks['old'][0]['daqp_passed']}, new {checks['new'][0]['daqp_passed']}.",
              "", f"Load average (1 min) at the start of each probe: {min(loads):.2f} to {max(loads):.2f} "
              f"(median {statistics.median(loads):.2f}) on {os.cpu_count()} cores; at the start of the run "
              f"{tuple(round(v, 2) for v in data['load_average_start'])}, at its end "
              f"{tuple(round(v, 2) for v in data['load_average_end'])}."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("old", type=Path, help="the source tree before (e.g. a git archive export)")
    parser.add_argument("new", type=Path, nargs="?", default=HERE.parents[1], help="the source tree after (default: this one)")
    parser.add_argument("--old-label", default="7c35fb0")
    parser.add_argument("--new-label", default="HEAD")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--configurations", type=int, default=120)
    parser.add_argument("--step-repeats", type=int, default=21)
    parser.add_argument("--law-repeats", type=int, default=400)
    parser.add_argument("--experiment-repeats", type=int, default=7)
    parser.add_argument("--help-runs", type=int, default=10)
    parser.add_argument("--quick", action="store_true", help="a smoke run: 1 round, few configurations and repeats")
    parser.add_argument("--no-write", action="store_true", help="print the table, write no results files")
    parser.add_argument("--parts", choices=("all", "free"), default="all",
                        help="free: only Experiment 1, the laws, free-contact steps and --help (minutes, not tens)")
    parser.add_argument("--output", default="redesign_timings", help="results name (default redesign_timings)")
    parser.add_argument("--title", default="Before/after timings of the redesign (issue 8), measured in one run")
    args = parser.parse_args(argv)
    if args.quick:
        args.rounds, args.configurations, args.step_repeats, args.law_repeats, args.help_runs = 1, 10, 3, 40, 2
        args.experiment_repeats = 2
    old, new = args.old.resolve(), args.new.resolve()
    load_start = os.getloadavg()
    measured = measure(old, new, args)
    rows = summarize(measured)
    data = {"old_tree": str(old), "old_label": args.old_label, "new_tree": str(new), "new_label": args.new_label,
            "rounds": args.rounds, "help_runs": args.help_runs, "configurations": args.configurations,
            "step_repeats": args.step_repeats, "law_repeats": args.law_repeats,
            "experiment_repeats": args.experiment_repeats,
            "load_average_start": load_start, "load_average_end": os.getloadavg(),
            "load_average_per_probe": [run["load_average"][0][0] for label in ("old", "new")
                                       for run in measured["runs"][label]],
            "checks": {label: [run["checks"] for run in measured["runs"][label]] for label in ("old", "new")},
            "rows": rows, "raw": measured, "title": args.title, "parts": args.parts}
    text = markdown(rows, data)
    print(text)
    if not args.no_write:
        from graspqp.bench import write_results

        write_results(args.output, data, text)
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == PROBE_FLAG:
        sys.path.remove(str(HERE.parent))  # the probed tree's own scripts, not this tree's, may be imported
        tree_arg, *numbers, parts_arg = sys.argv[2:]
        answer = probe(Path(tree_arg).resolve(), *(int(n) for n in numbers), parts=parts_arg)
        print(json.dumps(answer))
        raise SystemExit(0)
    raise SystemExit(main())
