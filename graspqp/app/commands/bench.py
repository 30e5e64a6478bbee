"""``mesh-grasp bench``: a quick solver comparison on recorded step QPs and closure LPs.

A few recorded step QPs and closure LPs are solved by every installed backend, re-checked
and timed (:func:`graspqp.bench.quick_bench`; the full report is ``benchmarks/solvers.py``).
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Sequence, TextIO

from ..backends import check_backend
from ..exits import EXIT_OK
from ..outputs import check_output_paths, print_written, write_outputs
from ..records import report_header

__all__ = ["check_backends", "summary_line", "run"]


def check_backends(names: Sequence[str] | None) -> None:
    """Raise CommandError unless every ``--backend`` is a known (EXIT_USAGE), installed (EXIT_SOLVER) QP backend."""
    for name in names or ():
        check_backend(name, "--backend")


def summary_line(result: Any, wall: float) -> str:
    """The one line every bench run prints: runs, clean backends, the default's figures, the LP default's."""
    info = result.info
    default = next((r for r in reversed(result.qp) if r.backend == info["default_solver"]), None)  # high_accuracy last
    if default is None and result.qp:
        default = result.qp[0]
    clean = [r.backend for r in result.qp if r.passed == r.problems]
    summary = (
        f"{len(result.qp)} QP runs on {sum(v['problems'] for v in info['problem_sets'].values())} problems: "
        f"{len(clean)} with every answer passing the re-check"
    )
    if default is not None:
        summary += (f"; {default.backend} ({default.accuracy}) {default.passed}/{default.problems}, "
                    f"{default.build_solve_sgm * 1e6:.1f} us build+solve")
    if result.lp:
        lp_default = next((r for r in result.lp if r.backend == info["default_closure_backend"]), result.lp[0])
        summary += f"; LP {lp_default.backend} {lp_default.passed}/{lp_default.problems}, {lp_default.solve_sgm * 1e6:.1f} us"
    return summary + f" ({wall:.1f} s)"


def _print_tables(result: Any, out: TextIO) -> None:
    from ...bench import format_table

    info = result.info
    sets = ", ".join(f"{name} {v['problems']}" for name, v in info["problem_sets"].items())
    print(f"mesh-grasp bench: {info['source_note']}; problems per set: {sets}; {info['repeats']} repeats", file=out)
    print("times: shifted geometric mean (shift 10 us) of per-problem medians; success: answers passing "
          "graspqp's re-check; slowdown: failures at 10 ms, 1.0 = best", file=out)
    print(format_table(result.qp), file=out)
    if result.lp:
        print(file=out)
        print(format_table(result.lp), file=out)


def run(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    """``mesh-grasp bench``: see the module docstring."""
    from ...bench import ACCURACIES, quick_bench

    check_backends(args.backend)
    check_output_paths(args.json)
    accuracies = ACCURACIES if args.accuracy == "both" else (args.accuracy,)
    started = time.perf_counter()
    result = quick_bench(
        problems=args.problems, repeats=args.repeats, accuracies=accuracies,
        backends=list(dict.fromkeys(args.backend)) if args.backend else None,
        lp_grasps=args.lp_grasps, generate=args.generate, seed=args.seed,
    )
    wall = time.perf_counter() - started
    summary = summary_line(result, wall)
    if not args.quiet:
        _print_tables(result, out)
    print(summary, file=out)
    report = None
    if args.json is not None:
        report = {**report_header("bench", argv), **result.to_dict(), "wall_time": wall}
    write_outputs(args.json, report, None, None)
    if not args.quiet:
        print_written(out, args.json)
    return EXIT_OK
