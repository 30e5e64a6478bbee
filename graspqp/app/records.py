"""The records of a ``mesh-grasp`` JSON report: header, grasps, trials and their summary.

Each function builds one part of a report as plain dicts and arrays (numpy arrays become
lists when the report is dumped); the fields are those of :mod:`graspqp.app.schema`. This
module is also the one place where the refinement results' ``details`` are read.
"""

from __future__ import annotations

import argparse
import time
from types import SimpleNamespace
from typing import Any, Sequence

import numpy as np

__all__ = [
    "closure_settings",
    "score",
    "report_header",
    "grasp_record",
    "limits_record",
    "solver_record",
    "trial_record",
    "summary_record",
    "failed_trials",
    "median",
]


def closure_settings(args: argparse.Namespace) -> Any:
    """The closure model of ``--mu``, ``--contact`` and ``--edges``."""
    from ..refine import ClosureSettings

    return ClosureSettings(mu=args.mu, contact=args.contact, edges=args.edges)


def score(surface: Any, contacts: np.ndarray, normals: np.ndarray, settings: Any) -> list[Any]:
    """Closure verdict and ε of (B, k, 3) grasps, judged exactly as refine() judges its results."""
    from ..refine import evaluate_closure

    grasps = [SimpleNamespace(contacts=c, normals=n, closure=None, quality=None) for c, n in zip(contacts, normals)]
    evaluate_closure(surface, grasps, settings)
    return grasps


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


def grasp_record(points: np.ndarray, contacts: np.ndarray, normals: np.ndarray, force_error: float, moment_error: float, scored: Any) -> dict[str, Any]:
    """One grasp: fingertip centres, contacts, normals, residuals, closure verdict and ε."""
    closure, quality = scored.closure, scored.quality
    return {
        "points": points,
        "contacts": contacts,
        "normals": normals,
        "force_error": float(force_error),
        "moment_error": float(moment_error),
        "closure": {
            "is_force_closure": bool(closure.is_force_closure),
            "margin": float(closure.margin),
            "rank": int(closure.rank),
            "status": closure.status,
            "solver": closure.solver,
        },
        "quality": {"epsilon": float(quality.epsilon), "status": quality.status},
    }


def median(values: Sequence[float]) -> float | None:
    """The median, or None for no values."""
    return float(np.median(values)) if len(values) else None


#: Per-step records of the QP stepper summarized in "limits" and "solver", not copied to "details".
PER_STEP_DETAILS = ("binding", "slack", "backend", "build_time", "solve_time", "check_time", "problems", "solver", "limits")


def limits_record(details: dict[str, Any]) -> dict[str, Any] | None:
    """The report's "limits" of one hand run: binding limits, violated (softened) rows."""
    if "binding" not in details:
        return None
    per_step = details["binding"]
    counts: dict[str, int] = {}
    for names in per_step:
        for name in names:
            counts[name] = counts.get(name, 0) + 1
    violated = sorted({name for slack in details.get("slack", ()) for name, value in slack.items() if value > 0})
    return {
        "binding": list(per_step[-1]) if per_step else [],
        "binding_steps": counts,
        "collisions": violated,
        "max_slack": float(details.get("max_slack", 0.0)),
        "fingertip_distance": details.get("fingertip_distance"),
    }


def solver_record(details: dict[str, Any]) -> dict[str, Any] | None:
    """The report's "solver" of one hand run: backend, solve count, fallbacks, times."""
    if "backend" not in details:
        return None
    backends = list(details["backend"])
    used = max(set(backends), key=backends.count) if backends else (details.get("solver") or [None])[0]
    return {
        "name": used,
        "solves": len(backends),
        "fallbacks": int(details.get("fell_back", 0)),
        "solve_time": float(np.sum(details.get("solve_time", ()))),
        "build_time": float(np.sum(details.get("build_time", ()))),
        "check_time": float(np.sum(details.get("check_time", ()))),
        "chain": list(details.get("solver") or ()),
    }


def trial_record(index: int, result: Any, initial: Any, start_query: Any) -> dict[str, Any]:
    """One trial: status, steps, the initial and final grasps, residual history, limits, solver."""
    return {
        "index": index,
        "converged": bool(result.converged),
        "status": result.status,
        "steps": int(result.steps),
        "initial": grasp_record(
            result.trajectory[0], start_query.contact, start_query.normal, result.history[0, 0], result.history[0, 1], initial
        ),
        "final": grasp_record(result.points, result.contacts, result.normals, result.force_error, result.moment_error, result),
        "history": {"force_error": result.history[:, 0], "moment_error": result.history[:, 1]},
        "limits": limits_record(result.details),
        "solver": solver_record(result.details),
        "details": {key: value for key, value in result.details.items() if key not in PER_STEP_DETAILS},
    }


def summary_record(records: list[dict[str, Any]], wall_time: float) -> dict[str, Any]:
    """Totals over the trial records: converged, force closure, medians, the best trial."""
    epsilons = [record["final"]["quality"]["epsilon"] for record in records]
    closed = [record for record in records if record["final"]["closure"]["is_force_closure"]]
    best = max(closed, key=lambda record: record["final"]["quality"]["epsilon"]) if closed else None
    return {
        "trials": len(records),
        "converged": sum(record["converged"] for record in records),
        "force_closure_initial": sum(record["initial"]["closure"]["is_force_closure"] for record in records),
        "force_closure": len(closed),
        "median_steps": median([record["steps"] for record in records]),
        "median_epsilon": median(epsilons),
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
