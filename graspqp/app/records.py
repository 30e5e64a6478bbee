"""The records of a ``mesh-grasp`` JSON report: header, grasps, trials and their summary.

Each function builds one part of a report as plain dicts and arrays (numpy arrays become
lists when the report is dumped); the fields are those of :mod:`graspqp.app.schema`. This
module is also the one place where the refinement results' typed ``step_records`` are read.
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Sequence

import numpy as np

__all__ = [
    "closure_settings",
    "report_header",
    "grasp_record",
    "limits_record",
    "solver_record",
    "trial_record",
    "best_trial",
    "group_record",
    "summary_record",
    "failed_trials",
    "median",
]


def closure_settings(args: argparse.Namespace) -> Any:
    """The closure model of ``--mu``, ``--contact`` and ``--edges``."""
    from ..refinement import ClosureSettings

    return ClosureSettings(mu=args.mu, contact=args.contact, edges=args.edges)


def report_header(command: str, argv: Sequence[str]) -> dict[str, Any]:
    """The fields every report starts with: schema version, command, tool, argv, time."""
    from .. import __version__
    from .schema import SCHEMA_VERSION

    return {
        "schema_version": SCHEMA_VERSION,
        "command": command,
        "tool": {"name": "mesh-grasp", "version": __version__},
        "argv": list(argv),
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def grasp_record(
    points: np.ndarray, contacts: np.ndarray, normals: np.ndarray, force_error: float, moment_error: float,
    closure: Any, quality: Any,
) -> dict[str, Any]:
    """One grasp: fingertip centres, contacts, normals, residuals, closure verdict and ε
    (null verdicts for a grasp not in contact)."""
    return {
        "points": points,
        "contacts": contacts,
        "normals": normals,
        "force_error": float(force_error),
        "moment_error": float(moment_error),
        "closure": None if closure is None else {
            "is_force_closure": bool(closure.is_force_closure),
            "margin": float(closure.margin),
            "rank": int(closure.rank),
            "status": closure.status,
            "solver": closure.solver,
        },
        "quality": None if quality is None else {"epsilon": float(quality.epsilon), "status": quality.status},
    }


def best_record(best: Any) -> dict[str, Any] | None:
    """The best feasible grasp of a trial, with its step (None when none was feasible)."""
    if best is None:
        return None
    return {"step": int(best.step), **grasp_record(best.points, best.contacts, best.normals, best.force_error,
                                                   best.moment_error, best.closure, best.quality)}


def outcome_record(result: Any) -> dict[str, Any]:
    """How a trial ran under its step rule (:class:`graspqp.refinement.outcomes.Outcome`)."""
    outcome = result.outcome
    return {
        "step_rule": outcome.step_rule, "accepted_steps": int(outcome.accepted_steps),
        "escapes": int(outcome.escapes), "escape_steps": list(outcome.escape_steps),
        "held_by": list(outcome.held_by), "crease_contacts": list(outcome.crease_contacts),
        "in_contact": bool(result.in_contact), "contact_tolerance": float(outcome.contact_tolerance),
    }


def median(values: Sequence[float]) -> float | None:
    """The median, or None for no values."""
    return float(np.median(values)) if len(values) else None


def limits_record(records: Any) -> dict[str, Any] | None:
    """The report's "limits" of one hand run: binding limits, violated (relaxed) rows."""
    if records is None:
        return None
    return {
        "binding": list(records.binding[-1]) if records.binding else [],
        "binding_steps": records.binding_counts,
        "collisions": list(records.relaxed_rows),
        "max_slack": float(records.max_slack),
        "fingertip_distance": records.fingertip_distance,
    }


def solver_record(records: Any) -> dict[str, Any] | None:
    """The report's "solver" of one hand run: backend, solve count, fallbacks, times."""
    if records is None:
        return None
    backends = list(records.backend)
    used = max(set(backends), key=backends.count) if backends else (list(records.solver_chain) or [None])[0]
    return {
        "name": used,
        "solves": records.solves,
        "fallbacks": records.fallbacks,
        "solve_time": float(np.sum(records.solve_time)),
        "build_time": float(np.sum(records.build_time)),
        "check_time": float(np.sum(records.check_time)),
        "chain": list(records.solver_chain),
    }


def details_record(records: Any) -> dict[str, Any]:
    """The report's "details" of one run: the QP stepper's run-level records (empty for free contacts)."""
    if records is None:
        return {}
    return {
        "stepper": "qp",
        "hand": records.hand,
        "stepper_status": records.stepper_status,
        "stopped_at": records.stopped_at,
        "message": records.message,
        "max_slack": records.max_slack,
        "slack_steps": records.slack_steps,
        "fell_back": records.fallbacks,
        "fingertip_distance": records.fingertip_distance,
        "contact_tolerance": records.contact_tolerance,
    }


def trial_record(index: int, result: Any, initial: tuple[Any, Any], start_query: Any) -> dict[str, Any]:
    """One trial: status, steps, the initial and final grasps, residual history, limits, solver.

    ``initial`` is the (closure, quality) pair of the start.
    """
    return {
        "index": index,
        "converged": bool(result.converged),
        "status": result.status,
        "steps": int(result.steps),
        "initial": grasp_record(
            result.trajectory[0], start_query.contact, start_query.normal, result.history[0, 0], result.history[0, 1],
            *initial,
        ),
        "final": grasp_record(result.points, result.contacts, result.normals, result.force_error, result.moment_error,
                              *_final_verdict(result)),
        "best": best_record(result.best),
        "outcome": outcome_record(result),
        "history": {"force_error": result.history[:, 0], "moment_error": result.history[:, 1]},
        "limits": limits_record(result.step_records),
        "solver": solver_record(result.step_records),
        "details": details_record(result.step_records),
        # A hand's joints at the end: what mesh-grasp validate poses the palm and links with.
        "final_configuration": None if result.step_records is None else result.configuration[-1],
    }


def best_trial(records: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The grasp to use: the converged, force-closure trial of largest final ε (the first on ties);
    None when no converged trial is force closure. A trial that did not converge never counts:
    its final fingertips need not touch the object."""
    candidates = [record for record in records if record["converged"] and _closed(record["final"])]
    return max(candidates, key=lambda record: record["final"]["quality"]["epsilon"]) if candidates else None


def group_record(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Totals over one group of trials (the converged ones, or the others): count, force closure, medians."""
    return {
        "trials": len(records),
        "force_closure": sum(_closed(record["final"]) for record in records),
        "median_steps": median([record["steps"] for record in records]),
        "median_epsilon": median(_epsilons(records)),
    }


def _final_verdict(result: Any) -> tuple[Any, Any]:
    """The last iterate's (closure, quality): its own verdict, None when it is not in contact."""
    final = getattr(result, "final", None)
    return (result.closure, result.quality) if final is None else (final.closure, final.quality)


def _closed(grasp: dict[str, Any]) -> bool:
    """Force closure of a grasp record (False when it has no verdict: not in contact)."""
    return grasp["closure"] is not None and grasp["closure"]["is_force_closure"]


def _epsilons(records: list[dict[str, Any]]) -> list[float]:
    """The final grasps' ε, of the trials that have one (in contact)."""
    return [record["final"]["quality"]["epsilon"] for record in records if record["final"]["quality"] is not None]


def summary_record(records: list[dict[str, Any]], wall_time: float) -> dict[str, Any]:
    """Totals over the trial records (all, then converged and not converged apart) and the best trial.

    A grasp not in contact has no closure verdict (null): it counts as not force closure and
    adds no ε to the medians.
    """
    best = best_trial(records)
    return {
        "trials": len(records),
        "converged": sum(record["converged"] for record in records),
        "force_closure_initial": sum(_closed(record["initial"]) for record in records),
        "force_closure": sum(_closed(record["final"]) for record in records),
        "median_steps": median([record["steps"] for record in records]),
        "median_epsilon": median(_epsilons(records)),
        "converged_trials": group_record([record for record in records if record["converged"]]),
        "not_converged_trials": group_record([record for record in records if not record["converged"]]),
        "best_trial": None if best is None else best["index"],
        "best_epsilon": None if best is None else best["final"]["quality"]["epsilon"],
        "wall_time": wall_time,
    }


def failed_trials(records: list[dict[str, Any]]) -> tuple[list[int], str] | None:
    """The trials a step QP stopped (status solver_failed) and the first one's message; None if none."""
    failed = [record for record in records if record["status"] == "solver_failed"]
    if not failed:
        return None
    message = failed[0]["details"].get("message") or "no backend solved a step QP"
    return [record["index"] for record in failed], message
