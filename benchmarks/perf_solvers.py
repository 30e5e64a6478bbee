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

Also measured: building a :class:`~graspqp.qp.QPProblem` from arrays (validation and the
stacked rows), which every step pays once whatever the backend, and the full default
path ``QPProblem(...)`` + ``QPSolver.solve`` as a control loop runs it.

Run:  /work/venv/bin/python benchmarks/perf_solvers.py [--quick]
Writes benchmarks/results/perf_solvers.md and .json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
import warnings

import numpy as np

from graspqp.bench import (
    DATA_DIRECTORY,
    RESULTS_DIRECTORY,
    compare_backends,
    drifting_problems,
    load_problems,
    machine as common_machine,
    random_problem,
    reference_solution,
)
from graspqp.qp import QPProblem
from graspqp.solvers import Backend, BackendAnswer, available_solvers, default_solver, make_solver
from graspqp.solvers.cvxpy_backend import CvxpyBackend

SIZES = ((6, 6), (7, 10), (9, 12))  # (n, rows of G); plus 2n box rows
RESULTS = RESULTS_DIRECTORY


class NaiveQpsolvers(Backend):
    """``qpsolvers.solve_qp`` with dense arrays and default options: the naive call."""

    requires = ("qpsolvers",)

    def __init__(self, solver: str) -> None:
        self.solver = solver
        self.name = f"naive qpsolvers.solve_qp({solver})"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        import qpsolvers

        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x = qpsolvers.solve_qp(problem.P, problem.q, problem.G, problem.h, problem.A, problem.b,
                                   problem.lb, problem.ub, solver=self.solver)
        elapsed = time.perf_counter() - start
        return BackendAnswer(x=x, status="solved" if x is not None else "not found", solve_time=elapsed)


def machine() -> dict:
    """graspqp.bench.machine() plus the load average at the start (this run's timings are load-sensitive)."""
    info = common_machine()
    return {**info, "nproc": info["cores"], "load_average_at_start": os.getloadavg()}


RECORDED = DATA_DIRECTORY / "step_problems.npz"


def problem_sets(steps: int) -> dict[str, list[QPProblem]]:
    rng = np.random.default_rng(2026)
    sets = {}
    if RECORDED.exists():  # the gripper's real steps, recorded by benchmarks/towel_roll.py
        recorded, _ = load_problems(RECORDED)
        sets[f"recorded towel-roll steps ({RECORDED.name})"] = recorded
    for n, m in SIZES:
        sets[f"n={n}, {m} rows + box, drift"] = drifting_problems(rng, n, m, steps)
        sets[f"n={n}, {m} rows + box, random"] = [random_problem(rng, n, m) for _ in range(steps)]
    return sets


def construction_time(problems: list[QPProblem], repeats: int) -> float:
    """Median seconds to build a QPProblem from the arrays of one step."""
    samples = []
    fields = [p.arrays() for p in problems]
    for _ in range(repeats):
        for f in fields:
            start = time.perf_counter()
            QPProblem(**f)
            samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def full_default_path(problems: list[QPProblem], repeats: int) -> float:
    """Median seconds of QPProblem(...) + QPSolver.solve with the default backend."""
    samples = []
    fields = [p.arrays() for p in problems]
    for _ in range(repeats):
        solver = make_solver(default_solver())
        for f in fields:
            start = time.perf_counter()
            solver.solve(QPProblem(**f))
            samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def us(seconds: float) -> str:
    return "-" if seconds != seconds else f"{seconds * 1e6:,.0f}" if seconds >= 1e-4 else f"{seconds * 1e6:.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer problems and repeats (a smoke run)")
    args = parser.parse_args()
    steps = 12 if args.quick else 40
    repeats_fast = 3 if args.quick else 15
    repeats_slow = 1 if args.quick else 3

    info = machine()
    sets = problem_sets(steps)
    default = default_solver()
    backends = list(available_solvers())
    slow = {name for name in backends if name.startswith(("qpsolvers:", "cvxpy:"))}
    baselines = {
        "cvxpy rebuilt per step (CLARABEL)": lambda: CvxpyBackend("CLARABEL", rebuild=True),
        "cvxpy rebuilt per step (OSQP)": lambda: CvxpyBackend("OSQP", rebuild=True),
        "naive qpsolvers.solve_qp(osqp)": lambda: NaiveQpsolvers("osqp"),
        "naive qpsolvers.solve_qp(clarabel)": lambda: NaiveQpsolvers("clarabel"),
    }
    started = time.perf_counter()
    report: dict = {"machine": info, "command": "/work/venv/bin/python benchmarks/perf_solvers.py"
                    + (" --quick" if args.quick else ""), "default": default, "sets": {}}
    for set_name, problems in sets.items():
        references = [reference_solution(p) for p in problems]
        rows = []
        for name in backends:
            repeats = repeats_slow if name in slow else repeats_fast
            rows += compare_backends(problems, [name], repeats=repeats, references=references)
        for label, factory in baselines.items():
            stats = compare_backends(problems, [factory], repeats=repeats_slow, references=references)[0]
            stats.backend = label
            rows.append(stats)
        by_name = {r.backend: r for r in rows}
        construct = construction_time(problems, repeats_fast)
        full = full_default_path(problems, repeats_fast)
        naive = by_name["cvxpy rebuilt per step (CLARABEL)"]
        entry = {
            "problems": len(problems),
            "n": problems[0].n, "rows": int(max(p.stacked.C.shape[0] for p in problems)),
            "qpproblem_construction_median": construct,
            "default_full_step_median": full,
            "ratio_naive_cvxpy_over_default_build_solve": naive.build_solve_median / by_name[default].build_solve_median,
            "ratio_naive_cvxpy_over_default_full_step": naive.build_solve_median / full,
            "backends": [r.to_dict() for r in rows],
        }
        report["sets"][set_name] = entry
        print(f"{set_name}: default {default} build+solve {us(by_name[default].build_solve_median)} µs, "
              f"full step {us(full)} µs, naive cvxpy {us(naive.build_solve_median)} µs, "
              f"ratio {entry['ratio_naive_cvxpy_over_default_full_step']:.0f}x", flush=True)
    report["elapsed_seconds"] = time.perf_counter() - started
    report["machine"]["load_average_at_end"] = os.getloadavg()
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "perf_solvers.json").write_text(json.dumps(report, indent=1, default=float))
    (RESULTS / "perf_solvers.md").write_text(markdown(report))
    print(f"wrote {RESULTS / 'perf_solvers.md'} and .json in {report['elapsed_seconds']:.0f} s")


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
