"""The solver-comparison report (issue 5): every QP and LP backend on the problems graspqp poses.

In the manner of qpbenchmark. First the test set is recorded: the step QPs actually posed
during

* ``experiment1``: the paper's Experiment 1 setting, free contacts on the ellipsoid with
  semi-axes 1, 2, 3 moved by the step QP (:class:`graspqp.hands.FreeContacts`, default
  limits: joint and step bounds), 4 seeded starts for each of the exact, approximate and
  switching laws with 2 contacts, and 3 starts of the exact law with 3 contacts;
* ``towel_roll``: the two-finger gripper on the towel roll (cylinder 0.10 m x 0.20 m on a
  table) with joint, step and collision limits, 6 starts of ``benchmarks/towel_roll.py``;
* ``bottles``: the same gripper and limits on ``meshes/mustard_bottle.stl`` and
  ``meshes/bleach_cleanser.stl`` (``benchmarks/bottles.py``'s starts), 3 starts each;

each subsampled to 100 problems across trials and kinds of step
(:func:`graspqp.bench.select_step_problems`, recorded by
:func:`graspqp.bench.record_problem_sets`) and saved with the runs' final grasps to
``benchmarks/data/step_problems_<set>.npz``. Then every installed QP backend solves every
problem at the ``default`` and ``high_accuracy`` settings, and every force-closure LP
backend solves the LPs of the final grasps and of random 2-contact (soft) and 3-contact
(hard) grasps with 8 cone edges. What is measured and how is the docstring of
:mod:`graspqp.bench` (the same code runs ``mesh-grasp bench``).

Writes ``benchmarks/results/solvers.md``, ``solvers.json`` and ``solvers.png``.

Run:  python benchmarks/solvers.py             (records the test set, then compares; ~2 min)
      python benchmarks/solvers.py --reuse     (compares on the recorded files)
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from graspqp import bench
from graspqp.bench import BackendRow
from graspqp.solvers import available_solvers, closure_backends, default_closure_backend, default_solver

SEED = 2010
RANDOM_GRASPS = 200  # per contact count, for the LP comparison
REPEATS = 5


def log(message: str) -> None:
    # Progress on stderr: stdout is silenced while solvers run (bench.quiet_stdout).
    print(message, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- report


def plot(qp_rows: list[BackendRow], lp_rows: list[BackendRow], path: Path, default_qp: str, default_lp: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r.backend for r in qp_rows))
    by_key = {(r.backend, r.accuracy): r for r in qp_rows}
    order = sorted(names, key=lambda n: by_key.get((n, "high_accuracy"), by_key.get((n, "default"))).build_solve_sgm)
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(10, 9.5), gridspec_kw={"height_ratios": [len(order), max(2, len(lp_rows)) * 0.75]},
    )
    height = 0.38
    colours = {"default": "#9ecae1", "high_accuracy": "#2171b5"}
    labels = {"default": "solver defaults", "high_accuracy": "graspqp settings (high accuracy)"}
    largest = max(r.build_solve_sgm for r in qp_rows if r.build_solve_sgm == r.build_solve_sgm)
    for offset, accuracy in ((-height / 2, "default"), (height / 2, "high_accuracy")):
        for i, name in enumerate(order):
            row = by_key.get((name, accuracy))
            if row is None:
                continue
            y = i + offset
            top.barh(y, row.build_solve_sgm * 1e6, height=height, color=colours[accuracy],
                     label=labels[accuracy] if i == 0 else None)
            failed = row.passed < row.problems
            top.text(row.build_solve_sgm * 1e6 * 1.08, y, f"{row.passed}/{row.problems} pass",
                     va="center", fontsize=8, color="#b2182b" if failed else "#333333",
                     fontweight="bold" if failed else "normal")
    top.set_yticks(range(len(order)))
    top.set_yticklabels([f"{n}  [default]" if n == default_qp else n for n in order])
    top.invert_yaxis()
    top.set_xscale("log")
    top.set_xlim(left=2.0, right=largest * 1e6 * 8)
    top.set_xlabel("build + solve time, shifted geometric mean (µs, shift 10 µs, log scale)")
    top.set_title(f"Step QPs: {qp_rows[0].problems} recorded problems (Experiment 1, towel roll, bottles)\n"
                  "label: answers passing graspqp's re-check (red: some failed)", fontsize=10)
    top.legend(loc="upper right", fontsize=8)
    top.grid(axis="x", which="both", alpha=0.3)

    lp_order = sorted(lp_rows, key=lambda r: r.solve_sgm)
    for i, row in enumerate(lp_order):
        bottom.barh(i, row.build_solve_sgm * 1e6, height=0.6, color="#41ab5d")
        failed = row.passed < row.problems
        bottom.text(row.build_solve_sgm * 1e6 * 1.08, i, f"{row.passed}/{row.problems} pass", va="center", fontsize=8,
                    color="#b2182b" if failed else "#333333")
    bottom.set_yticks(range(len(lp_order)))
    bottom.set_yticklabels([f"{r.backend}  [default]" if r.backend == default_lp else r.backend for r in lp_order])
    bottom.invert_yaxis()
    bottom.set_xscale("log")
    if lp_order:
        bottom.set_xlim(left=10.0, right=max(r.build_solve_sgm for r in lp_order) * 1e6 * 8)
    bottom.set_xlabel("build + solve time, shifted geometric mean (µs, log scale)")
    bottom.set_title(f"Force-closure LPs: {lp_rows[0].problems if lp_rows else 0} LPs (final and random grasps, 8 edges)",
                     fontsize=10)
    bottom.grid(axis="x", which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def settings_table(backends: Sequence[str]) -> str:
    lines = ["| backend | default: solver's own tolerances (options set) | high_accuracy: graspqp's settings |",
             "|---|---|---|"]
    for name in backends:
        default = bench.default_tolerances(name)
        options = bench.backend_settings(name, "default")
        if options:
            default += " (" + ", ".join(f"{k}={v}" for k, v in options.items()) + ")"
        high = ", ".join(f"{k}={v}" for k, v in bench.backend_settings(name, "high_accuracy").items()) or "none"
        lines.append(f"| {name} | {default} | {high} |")
    return "\n".join(lines)


def per_set_table(rows: list[BackendRow], sets: Sequence[str]) -> str:
    lines = ["| backend | accuracy | " + " | ".join(sets) + " | tight re-check (100x) |",
             "|---|---|" + "---:|" * (len(sets) + 1)]
    for row in rows:
        cells = [f"{row.per_set[s]['passed']}/{row.per_set[s]['problems']}" for s in sets]
        lines.append(f"| {row.backend} | {row.accuracy} | " + " | ".join(cells) + f" | {row.tight_passed}/{row.problems} |")
    return "\n".join(lines)


def verdict(qp_rows: list[BackendRow], lp_rows: list[BackendRow]) -> list[str]:
    lines = []
    high = [r for r in qp_rows if r.accuracy == "high_accuracy"]
    clean = [r for r in high if r.passed == r.problems]
    fastest = min(clean, key=lambda r: r.build_solve_sgm) if clean else None
    chosen = default_solver()
    default_row = next((r for r in high if r.backend == chosen), None)
    if default_row is not None:
        lines.append(
            f"- Default QP backend (`default_solver()`): **{chosen}**: {default_row.passed}/{default_row.problems} "
            f"answers pass the re-check, build+solve {bench.format_us(default_row.build_solve_sgm)} µs shifted geometric "
            f"mean (solve alone {bench.format_us(default_row.solve_sgm)} µs), worst primal residual "
            f"{bench.format_sci(default_row.worst_residual)}, max distance to the reference "
            f"{bench.format_sci(default_row.max_distance)}."
        )
    if fastest is not None:
        same = "the same backend" if fastest.backend == chosen else "NOT the coded default: revisit DEFAULT_PREFERENCE"
        lines.append(f"- Fastest backend with every answer passing (high accuracy): **{fastest.backend}** "
                     f"({bench.format_us(fastest.build_solve_sgm)} µs), {same}.")
    for accuracy in ("high_accuracy", "default"):
        failing = [r for r in qp_rows if r.accuracy == accuracy and r.passed < r.problems]
        if failing:
            text = ", ".join(f"{r.backend} {r.passed}/{r.problems}" for r in sorted(failing, key=lambda r: r.success_rate))
            lines.append(f"- {accuracy}: backends with rejected answers: {text}.")
        else:
            lines.append(f"- {accuracy}: every backend's every answer passed the re-check.")
    highs = next((r for r in high if r.backend == "qpsolvers:highs"), None)
    if highs is not None and "experiment1" in highs.per_set and highs.per_set["experiment1"]["passed"] < highs.per_set[
            "experiment1"]["problems"]:
        lines.append(f"- qpsolvers:highs passes {highs.per_set['experiment1']['passed']}/"
                     f"{highs.per_set['experiment1']['problems']} of the bound-only Experiment 1 steps at either setting: "
                     "its QP solver returns \"solved\" with components of ~1e-5 set to exactly 0 (the gradient there is "
                     "not 0); tightening its feasibility tolerances to 1e-10 did not change that in a check run.")
    lp_clean = [r for r in lp_rows if r.passed == r.problems]
    if lp_rows:
        lp_fastest = min(lp_clean, key=lambda r: r.build_solve_sgm) if lp_clean else None
        lp_default = default_closure_backend()
        row = next((r for r in lp_rows if r.backend == lp_default), None)
        if row is not None:
            lines.append(f"- Default LP backend (`default_closure_backend()`): **{lp_default}**: {row.passed}/{row.problems} "
                         f"pass, solve {bench.format_us(row.solve_sgm)} µs; fastest with every answer passing: "
                         f"**{lp_fastest.backend if lp_fastest else 'none'}**.")
        failing = [r for r in lp_rows if r.passed < r.problems]
        if failing:
            lines.append("- LP backends with rejected answers: " + ", ".join(f"{r.backend} {r.passed}/{r.problems}" for r in failing)
                         + ".")
    return lines


def markdown(report: dict[str, Any], qp_rows: list[BackendRow], lp_rows: list[BackendRow]) -> str:
    sets = report["problem_sets"]
    lines = [
        "# Solver comparison: the step QPs and force-closure LPs graspqp poses",
        "",
        "In the manner of [qpbenchmark](https://github.com/qpsolvers/qpbenchmark): a fixed test set of the "
        "problems graspqp really solves, every installed backend at two settings, and a success rate that "
        "counts an answer only when it passes graspqp's own re-check (`QPProblem.check` at the default "
        "`Tolerance`: primal 1e-7, optimality 1e-6; for LPs `optim.kkt` at 1e-7) — a solver's "
        "\"solved\" flag counts for nothing. Definitions: `graspqp/bench/` (the package docstring and `measure.py`).",
        "",
        "## Test set",
        "",
        "| set | problems | variables | rows of G | kinds of step | trials | final grasps | file |",
        "|---|---:|---|---|---|---:|---:|---|",
    ]
    for name, info in sets.items():
        kinds = ", ".join(f"{k} {v}" for k, v in sorted(info["kinds"].items()))
        low, high = info["inequality_rows"] or (0, 0)
        rows = "none (bounds only)" if high == 0 else f"{low}-{high}"
        lines.append(f"| {name} | {info['problems']} | {', '.join(map(str, info['variables']))} | {rows} | {kinds} | "
                     f"{info['trials']} | {info['final_grasps']} | `{Path(info['file']).name}` |")
    lines += [""] + [f"- {name}: {info['source']}." for name, info in sets.items()]
    refs = report["references"]
    lines += [
        "- Kinds: *binding* (a limit row or bound binding at the answer), *relaxed* (a violated limit relaxed: "
        "phase 2 of the step QP), *free* (nothing binding). Steps that no longer move (the converged tail) are "
        "left out. Each set is solved in recorded order as one sequence, so backends that keep a workspace "
        "warm-start from the previous problem.",
        "- References (high accuracy): "
        + "; ".join(f"{n}: {r['found']}/{r['problems']} found" for n, r in refs.items())
        + ". Cross-checked against exhaustive active-set enumeration (no solver) on "
        + ", ".join(f"{r['enumerated']} {n}" for n, r in refs.items() if r["enumerated"])
        + " problems: largest difference "
        + bench.format_sci(max((r["max_enumeration_gap"] or 0.0) for r in refs.values()))
        + ".",
        "",
        "## Settings",
        "",
        "*default*: the solver's own tolerances (only options that do not change accuracy are set); "
        "*high_accuracy*: the settings graspqp ships (`graspqp.solvers.make_backend`).",
        "",
        settings_table(list(dict.fromkeys(r.backend for r in qp_rows))),
        "",
        "## Step QPs",
        "",
        f"Times: per problem the median of {report['repeats']} passes; over problems the shifted geometric mean "
        "exp(mean(log(t + s))) − s (qpbenchmark's `shgeom` formula) with shift s = 10 µs (qpbenchmark's s = 10 "
        "in seconds would make every ratio 1.000 on microsecond solves). *build+solve* adds the backend's own "
        "data conversion/update to its solve. *slowdown* follows qpbenchmark: a problem whose answer failed "
        f"counts at a time limit of {bench.FAILURE_TIME * 1e3:g} ms (a missed step of a 100 Hz loop), divided by "
        "the best backend's mean at the same settings (1.0 = best). *worst primal*: the largest constraint "
        "violation among the answers with a point; *max ‖x−x_ref‖∞*: over passed answers; *max Δt vs ref* (LPs): the largest |margin − reference margin|.",
        "",
        "### high_accuracy",
        "",
        bench.format_table([r for r in qp_rows if r.accuracy == "high_accuracy"], markdown=True),
        "",
        "### default",
        "",
        bench.format_table([r for r in qp_rows if r.accuracy == "default"], markdown=True),
        "",
        "### Success per problem set",
        "",
        per_set_table(qp_rows, list(sets)),
        "",
        "First rejected answers per backend (see `solvers.json` for all rows):",
        "",
    ]
    for row in qp_rows:
        if row.failures:
            lines.append(f"- {row.backend} ({row.accuracy}): {row.failures[0]}")
    lp_sets = report["lp_sets"]
    lines += [
        "",
        "## Force-closure LPs",
        "",
        "The LP max t s.t. Wλ = 0, 1ᵀλ = 1, λ ≥ t of every grasp (μ = 0.5, 8 cone edges), built as "
        "`force_closure_from_wrenches` builds it; LPs that the rank and equilibrium tests decide before any "
        "solver are left out. Settings: as graspqp ships them (solver tolerance 1e-10; the LP backends take "
        "no other settings). Success: the backend claims an optimum and every re-check residual ≤ 1e-7. "
        "*build+solve* adds building the LP arrays (`build_closure_lp`) to the backend's `solve`. Reference "
        "margin: the first answer (highspy, daqp, clarabel, ...) with every residual ≤ 1e-9.",
        "",
        "| grasps | grasps | LPs solved | decided before solving | references |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, info in lp_sets.items():
        lines.append(f"| {name} | {info['grasps']} | {info['lps']} | {info['decided_before_solving']} | {info['references']} |")
    lines += [
        "",
        bench.format_table(lp_rows, markdown=True),
        "",

        "## Verdict",
        "",
        *verdict(qp_rows, lp_rows),
        "",
        "![build+solve time per backend, success rate annotated](solvers.png)",
        "",
        f"Load average (1, 5, 15 min) before the run {', '.join(f'{v:.1f}' for v in report['load_average_before'])}, "
        f"after {', '.join(f'{v:.1f}' for v in report['load_average_after'])} (above 2: other jobs shared the 2 "
        f"cores and times are pessimistic). Whole run: {report['wall_seconds']:.0f} s.",
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reuse", action="store_true", help="compare on the recorded files instead of recording anew")
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--repeats", type=int, default=REPEATS)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    load_before = bench.load_average()

    if args.reuse:
        sets = bench.load_problem_sets()
        missing = set(bench.PROBLEM_SET_FILES) - set(sets)
        if missing:
            parser.error(f"no recorded {', '.join(sorted(missing))} in {bench.data_directory()}: run without --reuse first")
    else:
        sets = bench.record_problem_sets(args.seed, progress=log)

    backends = list(available_solvers())
    with bench.quiet_stdout():
        log("references ...")
        references, reference_info = {}, {}
        for name, problem_set in sets.items():
            references[name], reference_info[name] = bench.reference_solutions(problem_set.problems)
        log(f"LP backends {', '.join(closure_backends())} ...")
        lp_rows, lp_sets = bench.closure_comparison(bench.lp_grasp_sets(sets, RANDOM_GRASPS, args.seed),
                                                    repeats=args.repeats, progress=log)
        log(f"QP backends {', '.join(backends)} ...")
        qp_rows = bench.qp_comparison(sets, backends, bench.ACCURACIES, repeats=args.repeats, references=references,
                                      progress=log)

    report: dict[str, Any] = {
        "problem_sets": {name: s.describe() for name, s in sets.items()},
        "references": reference_info,
        "repeats": args.repeats,
        "shift_seconds": bench.SHIFT,
        "failure_time_seconds": bench.FAILURE_TIME,
        "default_solver": default_solver(),
        "default_closure_backend": default_closure_backend(),
        "settings": {name: {acc: bench.backend_settings(name, acc) for acc in bench.ACCURACIES} for name in backends},
        "qp": [row.to_dict() for row in qp_rows],
        "lp": [row.to_dict() for row in lp_rows],
        "lp_sets": lp_sets,
        "load_average_before": load_before,
        "load_average_after": bench.load_average(),
        "wall_seconds": time.perf_counter() - started,
    }
    plot(qp_rows, lp_rows, bench.RESULTS_DIRECTORY / "solvers.png", default_solver(), default_closure_backend())
    json_path, md_path = bench.write_results("solvers", report, markdown(report, qp_rows, lp_rows))
    print(bench.format_table([r for r in qp_rows if r.accuracy == "high_accuracy"]))
    print(bench.format_table(lp_rows))
    print(f"wrote {json_path}, {md_path} and {bench.RESULTS_DIRECTORY / 'solvers.png'} in {report['wall_seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
