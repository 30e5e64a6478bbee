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
    "print_trial_table",
    "print_best_contacts",
    "print_projection_table",
    "closure_line",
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
    """The one line every refine run prints (``--quiet`` too)."""
    trials = summary["trials"]
    line = (
        f"{summary['converged']}/{trials} converged (median {summary['median_steps']:g} steps); "
        f"force closure ({contact}, mu={mu:g}): {summary['force_closure']}/{trials}, "
        f"{summary['force_closure_initial']}/{trials} at the start"
    )
    if summary["best_trial"] is not None:
        line += f"; best eps {format_epsilon(summary['best_epsilon'])} (trial {summary['best_trial']})"
    return line + f"  [{summary['wall_time']:.2f} s]"


def print_trial_table(records: list[dict[str, Any]], hand: Any, out: TextIO) -> None:
    """One row per trial; with a hand, the bodies whose limits bind at the last step."""
    limits = hand is not None
    header = f"{'trial':>5}  {'converged':<9} {'steps':>6} {'|f|':>9} {'|m|/L':>9}  {'closure':<7} {'eps':>8}"
    if limits:
        header += "  binding limits"
    print(header, file=out)
    for record in records:
        final = record["final"]
        # A last iterate not in contact has no verdict ("n/c"), never a force-closure one.
        closure = "n/c" if final["closure"] is None else ("yes" if final["closure"]["is_force_closure"] else "no")
        epsilon = "-" if final["quality"] is None else format_epsilon(final["quality"]["epsilon"])
        line = (
            f"{record['index']:>5}  {'yes' if record['converged'] else 'no':<9} {record['steps']:>6} "
            f"{final['force_error']:9.2e} {final['moment_error']:9.2e}  {closure:<7} {epsilon:>8}"
        )
        if limits:
            binding = (record["limits"] or {}).get("binding") or []
            # Row labels name the body and the obstacle piece ("collision:link1/object:p5:c3");
            # the table names the bodies, the report keeps the rows.
            bodies = list(dict.fromkeys(label.split("/")[0] for label in binding))
            line += "  " + (", ".join(bodies) if bodies else "-")
        print(line, file=out)


def print_best_contacts(records: list[dict[str, Any]], summary: dict[str, Any], out: TextIO) -> None:
    """The final contacts (and normals) of the best force-closure trial: the grasp to use."""
    if summary["best_trial"] is None:
        return
    final = records[summary["best_trial"]]["final"]
    print(f"best grasp (trial {summary['best_trial']}), contact points and outward normals:", file=out)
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
