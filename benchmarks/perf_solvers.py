"""Speed and reliability of every QP backend on step-sized problems (issue 3, item 4).

For n = 6, 7, 9 variables with a box (2n bound rows) and 6-12 inequality rows (18-30
constraint rows in all), two problem sets per size: a drifting trajectory (consecutive
control steps: same limits moved slightly) and independent random problems; and, when
``benchmarks/data/step_problems.npz`` is there, the gripper's step QPs recorded from the
towel-roll runs (n = 7, 8-12 collision rows + box, shapes varying from step to step). Every backend
solves each set in order, as one trajectory, several times; per problem the median time
over the repeats is kept (see :mod:`graspqp.bench.qp_measure`). Reported per backend:
success (answers that pass graspqp's re-check), median and shifted geometric mean of the
solve time, of build+solve (the backend's own data conversion/update plus its solve), and
of the whole checked call (build + solve + re-check), the worst primal residual and the
largest distance to a polished reference.

Baselines, measured in the same run: a cvxpy problem rebuilt from constants every step
(CLARABEL and OSQP), and a plain ``qpsolvers.solve_qp`` call with dense arrays and default
options on osqp and clarabel. The ratio naive-cvxpy / default is of medians, per size.

Also measured: building a :class:`~graspqp.optim.QPProblem` from arrays (validation and the
stacked rows), which every step pays once whatever the backend, and the full default
path ``QPProblem(...)`` + ``QPSolver.solve`` as a control loop runs it.

Run:  /work/venv/bin/python benchmarks/perf_solvers.py [--quick]
Writes benchmarks/results/perf_solvers.md and .json.
"""

from __future__ import annotations

import argparse
import json
import time

from graspqp.bench import RESULTS_DIRECTORY, load_average, machine, solver_speed


def us(seconds: float) -> str:
    return "-" if seconds != seconds else f"{seconds * 1e6:,.0f}" if seconds >= 1e-4 else f"{seconds * 1e6:.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer problems and repeats (a smoke run)")
    args = parser.parse_args()
    info = machine()
    info = {**info, "nproc": info["cores"], "load_average_at_start": load_average()}
    started = time.perf_counter()
    measured = solver_speed(quick=args.quick, progress=lambda line: print(line, flush=True))
    report: dict = {"machine": info, "command": "/work/venv/bin/python benchmarks/perf_solvers.py"
                    + (" --quick" if args.quick else ""), **measured}
    report["elapsed_seconds"] = time.perf_counter() - started
    report["machine"]["load_average_at_end"] = load_average()
    RESULTS_DIRECTORY.mkdir(parents=True, exist_ok=True)
    (RESULTS_DIRECTORY / "perf_solvers.json").write_text(json.dumps(report, indent=1, default=float))
    (RESULTS_DIRECTORY / "perf_solvers.md").write_text(markdown(report))
    print(f"wrote {RESULTS_DIRECTORY / 'perf_solvers.md'} and .json in {report['elapsed_seconds']:.0f} s")


def markdown(report: dict) -> str:
    info = report["machine"]
    lines = [
        "# QP backends on step-sized problems",
        "",
        f"Command: `{report['command']}`  ",
        f"Machine: {info['nproc']} cores, {info['cpu']}, Python {info['python']}; load average "
        f"{info['load_average_at_start'][0]:.2f} at start, {info['load_average_at_end'][0]:.2f} at end "
        "(the machine is shared: medians over repeats).  ",
        "Packages: " + ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v) + ".",
        "",
        f"Default backend: **{report['default']}** (fastest median build+solve among the backends that "
        "passed every re-check).",
        "",
        "Times are medians in µs per problem (SGM: shifted geometric mean, shift 10 µs). *build+solve*: the "
        "backend's own conversion/update plus its solve call; *checked*: build + solve + graspqp's re-check "
        "(what `QPSolver.solve` costs); *full step*: building the `QPProblem` from arrays and the checked "
        "solve with the default backend. *passed*: answers that pass the re-check (feasibility within 1e-7, "
        "KKT stationarity within 1e-6 relative); *dist*: largest ‖x − x_ref‖∞ among them, against a reference "
        "polished on its active set.",
        "",
    ]
    for set_name, entry in report["sets"].items():
        lines += [
            f"## {set_name} ({entry['problems']} problems, n = {entry['n']}; up to {entry['rows']} two-sided rows, "
            f"i.e. {entry['rows'] + entry['n']} one-sided)",
            "",
            f"QPProblem construction {us(entry['qpproblem_construction_median'])} µs; full default step "
            f"{us(entry['default_full_step_median'])} µs. Naive cvxpy (rebuilt, CLARABEL) / default: "
            f"**{entry['ratio_naive_cvxpy_over_default_build_solve']:.0f}x** on build+solve, "
            f"**{entry['ratio_naive_cvxpy_over_default_full_step']:.0f}x** against the full default step.",
            "",
            "| backend | passed | solve | build+solve | checked | SGM build+solve | worst violation | dist |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for row in entry["backends"]:
            lines.append(
                f"| {row['backend']} | {row['passed']}/{row['problems']} | {us(row['solve_median'])} | "
                f"{us(row['build_solve_median'])} | {us(row['checked_median'])} | {us(row['build_solve_sgm'])} | "
                f"{row['worst_primal_residual']:.1e} | {row['max_distance']:.1e} |"
            )
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
