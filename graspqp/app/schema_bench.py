"""The fields of the ``mesh-grasp bench --json`` report (:data:`BENCH_FIELDS`), after the header.

The rows are :class:`graspqp.bench.BackendRow` as dicts (layouts ``qp`` and ``lp`` of
:data:`graspqp.bench.LAYOUTS`); the other fields are :func:`graspqp.bench.quick_bench`'s ``info``.
"""

from __future__ import annotations

from typing import Any

from .schema_nodes import array_node as _array
from .schema_nodes import integer_node as _integer
from .schema_nodes import map_node as _map
from .schema_nodes import number_node as _number
from .schema_nodes import object_node as _object
from .schema_nodes import string_node as _string

__all__ = ["BENCH_DESCRIPTION", "BENCH_FIELDS"]


def _statistic(description: str) -> dict[str, Any]:
    # A mean, median or distance over no value (no answer passed, no reference) is NaN: null.
    return _number(description + "; null when there was nothing to measure.", nullable=True, minimum=0)


def _set_counts(key: str, what: str, noun: str) -> dict[str, Any]:
    return _map(
        f"Per {noun} set, by name: its {what} and how many answers passed.",
        _object(
            f"One {noun} set.",
            {key: _integer(f"{what[0].upper()}{what[1:]} in the set.", minimum=0), "passed": _integer("Answers passing the re-check.", minimum=0)},
        ),
    )


_FAILURES = _array(
    "The first few rejected answers (set[index], the backend's status, the re-check's reason) and calls that raised.",
    {"type": "string", "description": "failure"},
)

_SLOWDOWN = {
    "slowdown": _statistic(
        "penalized_sgm over the best row's (for QP rows, the best at the same accuracy): 1.0 = best, qpbenchmark's convention"
    ),
    "penalized_sgm": _statistic(
        "Shifted geometric mean of build+solve times with every failed answer counted at failure_time_seconds, seconds"
    ),
}

_QP_ROW = _object(
    "One QP backend at one accuracy over every problem set (graspqp.bench.BackendRow, layout qp); times in seconds.",
    {
        "backend": _string("QP backend name (see mesh-grasp solvers)."),
        "accuracy": _string("high_accuracy: graspqp's settings; default: the solver's own tolerances.", enum=["high_accuracy", "default"]),
        "settings": {"type": "object", "description": "The backend's options at this accuracy, as passed to it."},
        "problems": _integer("Step QPs solved.", minimum=0),
        "passed": _integer("Answers passing graspqp's re-check at its default tolerance.", minimum=0),
        "tight_passed": _integer("Answers passing the re-check at a 100x tighter tolerance.", minimum=0),
        "errors": _integer("Calls that raised.", minimum=0),
        "no_point": _integer("Answers without a point.", minimum=0),
        "success_rate": _statistic("passed / problems"),
        "solve_sgm": _statistic("Shifted geometric mean over problems of the per-problem median solve time"),
        "build_solve_sgm": _statistic("The same of build+solve (the backend's data conversion or update, and its solve)"),
        "checked_sgm": _statistic("The same of the whole checked call (build, solve, re-check)"),
        "solve_median": _statistic("Median over problems of the per-problem median solve time"),
        "build_solve_median": _statistic("The same of build+solve"),
        "worst_primal_residual": _number("Largest constraint violation among the answers that had a point (0 if none).", minimum=0),
        "max_distance": _statistic("Largest ‖x − x_ref‖∞ among passed answers, x_ref the high-accuracy reference"),
        "per_set": _set_counts("problems", "step QPs", "problem"),
        "failures": _FAILURES,
        **_SLOWDOWN,
    },
)

_LP_ROW = _object(
    "One force-closure LP backend over every grasp set (graspqp.bench.BackendRow, layout lp); times in seconds.",
    {
        "backend": _string("LP backend name."),
        "lps": _integer("Closure LPs solved (those not decided before solving).", minimum=0),
        "passed": _integer("Answers claimed optimal that pass graspqp's re-check.", minimum=0),
        "errors": _integer("Calls that raised.", minimum=0),
        "success_rate": _statistic("passed / lps"),
        "solve_sgm": _statistic("Shifted geometric mean over LPs of the per-LP median solve time"),
        "build_solve_sgm": _statistic("The same with the LP's build time added"),
        "solve_median": _statistic("Median over LPs of the per-LP median solve time"),
        "worst_residual": _number("Largest re-check residual among answers with a point (0 if none).", minimum=0),
        "max_margin_distance": _statistic("Largest |margin − reference margin| among passed answers"),
        "per_set": _set_counts("lps", "closure LPs", "grasp"),
        "failures": _FAILURES,
        **_SLOWDOWN,
    },
)

BENCH_DESCRIPTION = (
    "mesh-grasp bench --json: recorded step QPs solved by every installed QP backend, closure LPs by every LP "
    "backend (graspqp.bench.quick_bench); an answer counts as a success only if it passes graspqp's re-check."
)

BENCH_FIELDS: dict[str, Any] = {
    "problem_sets": _map(
        "The step-QP problem sets, by name (experiment1, towel_roll, bottles; generated: experiment1, towel_roll).",
        _object(
            "One problem set.",
            {
                "problems": _integer("Problems taken from the set (--problems, evenly spread).", minimum=0),
                "source": _string('The recorded .npz file read, or "generated on the fly".'),
            },
        ),
    ),
    "source_note": _string("Where the problem sets came from (the first printed line)."),
    "repeats": _integer("Timing passes; per problem the median is kept.", minimum=1),
    "accuracies": _array(
        "Accuracy levels compared, in order.", {"type": "string", "description": "accuracy", "enum": ["high_accuracy", "default"]}
    ),
    "references": _map(
        "Per problem set, the high-accuracy reference solutions the answers are compared with.",
        _object(
            "References of one set.",
            {
                "problems": _integer("Problems in the set.", minimum=0),
                "found": _integer("Problems with a verified reference.", minimum=0),
                "enumerated": _integer("References also compared with exhaustive active-set enumeration.", minimum=0),
                "max_enumeration_gap": _number(
                    "Largest ‖x_ref − x_enum‖∞ among those (null when none was enumerated).", nullable=True, minimum=0
                ),
            },
        ),
    ),
    "lp_sets": _map(
        "Per grasp set of the LP comparison (final grasps of the recorded runs, random grasps); empty with --lp-grasps 0.",
        _object(
            "One grasp set.",
            {
                "grasps": _integer("Grasps in the set.", minimum=0),
                "lps": _integer("Closure LPs left to solve.", minimum=0),
                "decided_before_solving": _integer("Grasps whose LP was infeasible, decided before any solver.", minimum=0),
                "references": _integer("LPs with a reference margin.", minimum=0),
            },
        ),
    ),
    "default_solver": _string("The QP backend mesh-grasp refine uses by default (null if none is installed).", nullable=True),
    "default_closure_backend": _string("The LP backend tried first (null if none is installed).", nullable=True),
    "shift_seconds": _number("Shift s of the shifted geometric means exp(mean(log(t + s))) − s, seconds.", minimum=0),
    "failure_time_seconds": _number("Time a failed answer counts as in penalized_sgm, seconds.", minimum=0),
    "qp": _array("One row per QP backend and accuracy, in the order run.", _QP_ROW),
    "lp": _array("One row per LP backend (empty with --lp-grasps 0).", _LP_ROW),
    "wall_time": _number("Seconds the comparison took.", minimum=0),
}
"""Every field of a bench report after the header, in the order written."""
