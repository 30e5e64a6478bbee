"""Per-object summaries (stored with each partition and in the manifest) and their table."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .. import __version__
from .schema import SCHEMA_VERSION
from .worker import UnitResult

#: Object states: rows written; mesh unusable (zero rows); task failed or not run yet (no partition).
OBJECT_STATES = ("done", "skipped", "failed", "pending")


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def object_summary(results: Sequence[UnitResult], fingerprint: str) -> dict[str, Any]:
    """The summary of one object from its units' results (all its trials, or its skip reason)."""
    unit = results[0].unit
    tables = [result.table for result in results if result.table is not None]
    skipped = next((result.skipped for result in results if result.skipped is not None), None)
    columns: dict[str, list[Any]] = {"status": [], "converged": [], "force_closure": [], "epsilon": [], "steps": [],
                                     "time_trial_s": []}
    if skipped is None:
        for table in tables:
            for name in columns:
                columns[name] += table.column(name).to_pylist()
    statuses = columns["status"]
    epsilons = [value for value, closed in zip(columns["epsilon"], columns["force_closure"]) if closed]
    return {
        "object_id": unit.spec.id,
        "source": unit.spec.source,
        "mesh_sha256": unit.content_hash,
        "state": "skipped" if skipped is not None else "done",
        "reason": skipped,
        "warnings": sorted({text for result in results for text in result.warnings}),
        "trials": unit.settings.trials,
        "rows": len(statuses),
        "statuses": {name: statuses.count(name) for name in sorted(set(statuses))},
        "converged": int(sum(columns["converged"])),
        "force_closure": int(sum(bool(value) for value in columns["force_closure"])),
        "median_steps": _median([value for value in columns["steps"] if value is not None]),
        "median_epsilon": _median([value for value in columns["epsilon"] if value is not None]),
        "best_epsilon": max(epsilons) if epsilons else None,
        "load_time": max((result.load_time for result in results), default=0.0),
        "loads": sum(result.loaded for result in results),  # units whose worker had to load the object
        "trial_time": float(sum(columns["time_trial_s"])),
        "fingerprint": fingerprint,
        "graspqp_version": __version__,
        "schema_version": SCHEMA_VERSION,
    }


def unwritten_summary(spec: Any, trials: int, error: str | None) -> dict[str, Any]:
    """An object without a partition: "failed" (its task raised ``error``) or "pending" (not run yet).

    ``--resume`` runs both again.
    """
    return {"object_id": spec.id, "source": spec.source, "state": "pending" if error is None else "failed",
            "reason": error, "warnings": [], "trials": trials, "rows": 0, "statuses": {}, "converged": 0,
            "force_closure": 0}


def totals(summaries: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Counts over objects: by state, rows, converged, force closure."""
    return {
        "objects": len(summaries),
        **{state: sum(s["state"] == state for s in summaries) for state in OBJECT_STATES},
        "rows": sum(s["rows"] for s in summaries),
        "converged": sum(s["converged"] for s in summaries),
        "force_closure": sum(s["force_closure"] for s in summaries),
    }


def _number(value: float | None, digits: str = ".4f") -> str:
    return "-" if value is None else format(value, digits)


def _share(count: int, rows: int) -> str:
    return f"{count / rows:.0%}" if rows else "-"


def format_summary(summaries: Sequence[dict[str, Any]]) -> str:
    """A table: per object its state, convergence, force closure and ε; a totals line last."""
    width = max([len("object")] + [len(s["object_id"]) for s in summaries])
    lines = [f"{'object':<{width}}  {'state':<7} {'rows':>5} {'converged':>10} {'closure':>10} "
             f"{'median eps':>10} {'best eps':>9} {'steps':>6}"]
    for s in summaries:
        line = (f"{s['object_id']:<{width}}  {s['state']:<7} {s['rows']:>5} "
                f"{_share(s['converged'], s['rows']):>10} {_share(s['force_closure'], s['rows']):>10} "
                f"{_number(s.get('median_epsilon')):>10} {_number(s.get('best_epsilon')):>9} "
                f"{_number(s.get('median_steps'), '.0f'):>6}")
        if s.get("reason"):
            line += f"  {s['reason']}"
        lines.append(line)
    total = totals(summaries)
    rows = max(total["rows"], 1)
    states = ", ".join(f"{total[state]} {state}" for state in OBJECT_STATES if total[state] or state == "done")
    lines.append(f"{total['objects']} objects ({states}), "
                 f"{total['rows']} rows: {total['converged'] / rows:.0%} converged, "
                 f"{total['force_closure'] / rows:.0%} force closure")
    return "\n".join(lines)
