"""What ``mesh-grasp refine`` and ``check`` print: the object line, tables, summary lines.

Everything here reads the report records of :mod:`graspqp.app.records`, so the printed
numbers are the reported ones.
"""

from __future__ import annotations

import math
from typing import Any, TextIO

import numpy as np

from .loading import LoadedObject

__all__ = [
    "object_line",
    "format_epsilon",
    "summary_line",
    "no_best_grasp",
    "print_trial_table",
    "print_best_contacts",
    "print_projection_table",
    "closure_line",
    "holds_cell",
    "print_validation_table",
    "validation_line",
]


def object_line(loaded: LoadedObject) -> str:
    """The object in one line: name, where it came from, faces, rho and L."""
    info = loaded.info
    where = {"bundled": "bundled mesh", "mesh": "mesh", "analytic": "analytic"}[info["source"]]
    name = info["argument"] if info["source"] != "analytic" else info["description"]
    extra = f", {info['faces']} faces" if info["faces"] is not None else ""
    return f"{name} ({where}{extra}, rho = {info['fingertip_radius']:g} m, L = {info['characteristic_length']:.4g} m)"


def format_epsilon(value: float) -> str:
    """ε with four decimals, in scientific notation below 1e-4, and 0 as "0"."""
    if value == 0:
        return "0"
    return f"{value:.4f}" if value >= 1e-4 else f"{value:.1e}"


def summary_line(summary: dict[str, Any], contact: str, mu: float) -> str:
    """The one line every refine run prints (``--quiet`` too): converged and other trials apart, the best grasp."""
    trials, converged, others = summary["trials"], summary["converged_trials"], summary["not_converged_trials"]
    steps = []
    if converged["trials"]:
        steps.append(f"median {converged['median_steps']:g} steps")
    if others["trials"]:
        steps.append(f"{others['trials']} not converged, median {others['median_steps']:g} steps")
    line = (
        f"{summary['converged']}/{trials} converged ({'; '.join(steps) or 'no trials'}); "
        f"force closure ({contact}, mu={mu:g}): {summary['force_closure']}/{trials} "
        f"({converged['force_closure']} converged, {others['force_closure']} not converged), "
        f"{summary['force_closure_initial']}/{trials} at the start"
    )
    if summary["best_trial"] is not None:
        line += f"; best eps {format_epsilon(summary['best_epsilon'])} (trial {summary['best_trial']})"
    else:
        line += f"; {no_best_grasp(summary)}"
    return line + f"  [{summary['wall_time']:.2f} s]"


def no_best_grasp(summary: dict[str, Any]) -> str:
    """Why there is no best grasp: no trial converged, or no converged trial is force closure."""
    if summary["converged"] == 0:
        return f"no best grasp: none of the {summary['trials']} trials converged"
    return f"no best grasp: none of the {summary['converged']} converged trials is force closure"


def print_trial_table(records: list[dict[str, Any]], hand: Any, out: TextIO) -> None:
    """One row per trial; with a hand, the bodies whose limits bind at the last step."""
    limits = hand is not None
    header = f"{'trial':>5}  {'converged':<9} {'steps':>6} {'|f|':>9} {'|m|/L':>9}  {'closure':<7} {'eps':>8}"
    validated = any("validation" in record for record in records)
    if validated:
        header += f"  {'holds':<16}"
    if limits:
        header += "  binding limits"
    print(header.rstrip(), file=out)
    for record in records:
        final = record["final"]
        # A last iterate not in contact has no verdict ("n/c"), never a force-closure one.
        closure = "n/c" if final["closure"] is None else ("yes" if final["closure"]["is_force_closure"] else "no")
        epsilon = "-" if final["quality"] is None else format_epsilon(final["quality"]["epsilon"])
        line = (
            f"{record['index']:>5}  {'yes' if record['converged'] else 'no':<9} {record['steps']:>6} "
            f"{final['force_error']:9.2e} {final['moment_error']:9.2e}  {closure:<7} {epsilon:>8}"
        )
        if validated:
            line += f"  {holds_cell(record.get('validation')):<16}"
        if limits:
            binding = (record["limits"] or {}).get("binding") or []
            # Row labels name the body and the obstacle piece ("collision:link1/object:p5:c3");
            # the table names the bodies, the report keeps the rows.
            bodies = list(dict.fromkeys(label.split("/")[0] for label in binding))
            line += "  " + (", ".join(bodies) if bodies else "-")
        print(line.rstrip(), file=out)


def print_best_contacts(records: list[dict[str, Any]], summary: dict[str, Any], out: TextIO) -> None:
    """The final contacts (and normals) of the best converged force-closure trial, the grasp to use;
    or the line saying there is none."""
    if summary["best_trial"] is None:
        print(f"{no_best_grasp(summary)} (the report keeps every trial's final grasp)", file=out)
        return
    final = records[summary["best_trial"]]["final"]
    print(f"best grasp (trial {summary['best_trial']}, converged), contact points and outward normals:", file=out)
    for point, normal in zip(final["contacts"], final["normals"]):
        coordinates = ", ".join(f"{value:+.4f}" for value in point)
        direction = ", ".join(f"{value:+.3f}" for value in normal)
        print(f"  p = ({coordinates}) m   n = ({direction})", file=out)


def print_projection_table(given: np.ndarray, query: Any, force_error: float, moment_error: float, out: TextIO) -> None:
    """``check``: per given point, how far it moved onto the object, its contact and normal."""
    print(f"{'contact':>7}  {'given (m)':<29} {'moved (m)':>9}  {'contact on the object (m)':<29} normal", file=out)
    for index in range(given.shape[0]):
        row = lambda v: "(" + ", ".join(f"{x:+.4f}" for x in v) + ")"  # noqa: E731
        moved = float(np.linalg.norm(query.contact[index] - given[index]))
        print(f"{index:>7}  {row(given[index]):<29} {moved:9.2e}  {row(query.contact[index]):<29} {row(query.normal[index])}", file=out)
    print(f"|f| = {force_error:.3g}, |m|/L = {moment_error:.3g}", file=out)


def closure_line(grasp: dict[str, Any], contact: str, mu: float, edges: int) -> str:
    """``check``'s verdict line: force closure (status, rank, margin) and Ferrari-Canny ε."""
    closure, quality = grasp["closure"], grasp["quality"]
    margin = "-inf" if closure["margin"] is None or not math.isfinite(closure["margin"]) else f"{closure['margin']:.3g}"
    return (
        f"force closure ({contact}, mu={mu:g}, {edges} edges): "
        f"{'yes' if closure['is_force_closure'] else 'no'} ({closure['status']}, rank {closure['rank']}, margin {margin}); "
        f"Ferrari-Canny eps = {format_epsilon(quality['epsilon'])} ({quality['status']})"
    )


def holds_cell(validation: dict[str, Any] | None) -> str:
    """A validation record in a table cell: "yes", "no (slipped)"; with pose noise its success probability."""
    if validation is None:
        return "-"
    text = "yes" if validation["success"] else f"no ({validation['status']})"
    if validation["success_probability"] is not None:
        text += f" p={validation['success_probability']:.2f}"
    return text


def print_validation_table(trials: list[dict[str, Any]], validations: list[dict[str, Any]], out: TextIO) -> None:
    """``validate``: per trial the refinement's verdicts beside the physical one, its drifts and failures."""
    print(f"{'trial':>5}  {'converged':<9} {'closure':<7} {'eps':>8}  {'holds':<16} {'drift mm':>8} {'rot deg':>7}  failed",
          file=out)
    for trial, validation in zip(trials, validations):
        closure = "yes" if trial["final"]["closure"]["is_force_closure"] else "no"
        failed = ", ".join(validation["failed"]) or "-"
        print(
            f"{trial['index']:>5}  {'yes' if trial['converged'] else 'no':<9} {closure:<7} "
            f"{format_epsilon(trial['final']['quality']['epsilon']):>8}  {holds_cell(validation):<16} "
            f"{validation['max_position_drift'] * 1000:8.2f} {validation['max_rotation_drift']:7.2f}  {failed}",
            file=out,
        )


def validation_line(section: dict[str, Any]) -> str:
    """The one line a validation prints (``--quiet`` too): hold rates overall, converged, force closure."""
    summary, settings = section["summary"], section["settings"]

    def rate(held: int, count: int) -> str:
        return f"{held}/{count}" + (f" ({100.0 * held / count:.0f} %)" if count else "")

    line = (
        f"physics ({settings['preset']} protocol v{settings['protocol_version']}): held {rate(summary['held'], summary['validated'])}; "
        f"converged {rate(summary['held_converged'], summary['converged'])}; "
        f"force closure {rate(summary['held_force_closure'], summary['force_closure'])}"
    )
    if summary["mean_success_probability"] is not None:
        line += f"; mean success probability under noise {summary['mean_success_probability']:.2f}"
    return line + f"  [{summary['wall_time']:.2f} s]"
