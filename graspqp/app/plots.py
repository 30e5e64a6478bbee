"""Figures of refined grasps: residual curves and a 3-D view of the object and its contacts.

* :func:`plot_refinement` — one PNG: on the left ‖f‖ and ‖m‖/L against iteration (log
  scale, one curve per trial, dashed where a trial did not converge, the tolerance as a
  dotted line); on the right the object with, per trial, the initial contacts (hollow),
  the path each contact slid along, the final contacts (filled) with their outward normals,
  the final grasp's contact polygon, and the hand's bodies when a hand was used. A trial has
  one colour in both panels.
* :func:`plot_grasp` — the 3-D view alone, for one grasp (``mesh-grasp check --plot``).

The 3-D view is drawn by :mod:`graspqp.app.scene`. matplotlib is imported when a figure is
drawn, through its object-oriented API with the Agg canvas: importing this module costs
nothing, and no global backend is changed.
"""

from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..surfaces.base import Surface
from .scene import contact_paths, display_mesh, draw_friction_cones, draw_grasps, grasp_legend, trial_colors

__all__ = ["plot_refinement", "plot_grasp", "display_mesh", "MAX_DRAWN_TRIALS"]

#: At most this many trials get paths and contacts in the 3-D view (all get residual curves).
MAX_DRAWN_TRIALS = 8

#: The colour of trials not drawn in 3-D (their residual curves only).
_GREY = (0.62, 0.62, 0.62, 0.6)


def _save(figure: Any, path: str | os.PathLike[str]) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    figure.savefig(path, format="png", dpi=110)


def _residual_panel(
    ax: Any,
    histories: Sequence[NDArray[np.float64]],
    converged: Sequence[bool],
    colors: Sequence[Any],
    tol: float,
    ylabel: str,
) -> None:
    # Residuals are often exactly 0 (‖m‖ on a sphere): draw them on a floor just above the
    # bottom edge and say so, rather than dropping them from the log axis.
    floor = tol * 1e-3
    clipped = False
    for history, done, color in zip(histories, converged, colors):
        clipped |= bool(np.any(history < floor))
        values = np.maximum(history, floor)
        ax.plot(np.arange(values.shape[0]), values, color=color, linewidth=1.3, linestyle="-" if done else "--", alpha=0.9)
    ax.axhline(tol, color="black", linestyle=":", linewidth=1.0)
    ax.text(1.0, tol, " tol", transform=ax.get_yaxis_transform(), va="center", ha="left", fontsize=8)
    ax.set_yscale("log")
    top = max(float(np.nanmax(history)) for history in histories) if histories else 1.0
    ax.set_ylim(floor / 2.0, max(top, tol) * 3.0)
    if clipped:
        from matplotlib.ticker import FuncFormatter, LogFormatterSciNotation

        plain = LogFormatterSciNotation()

        def label(value: float, position: int | None = None) -> str:
            text = plain(value, position)
            if text and abs(value / floor - 1.0) < 1e-6:
                return r"$\leq$" + text
            return text

        ax.yaxis.set_major_formatter(FuncFormatter(label))
    ax.set_ylabel(ylabel)
    ax.grid(True, which="major", alpha=0.3)


def _iteration_limit(ax: Any, results: Sequence[Any]) -> str:
    """Zoom on the converged trials when unconverged ones ran far longer; return a note saying so."""
    done = [int(result.steps) for result in results if result.converged]
    longest = max(int(result.steps) for result in results)
    if not done or longest <= 3 * max(max(done), 10):
        return ""
    right = 1.5 * max(max(done), 10)
    ax.set_xlim(-0.02 * right, right)
    return f"  (dashed: not converged, run on to {longest} steps)"


def _trial_palette(count: int, hand: Any, hand_trial: int) -> tuple[list[int], dict[int, Any], list[int]]:
    """(trials drawn in 3-D, their colours, every trial in drawing order: grey ones first)."""
    drawn = list(range(min(count, MAX_DRAWN_TRIALS)))
    if hand is not None and hand_trial not in drawn:
        drawn[-1] = hand_trial
    palette = trial_colors(len(drawn))
    colour_of = {index: palette[position] for position, index in enumerate(drawn)}
    # Grey trials first, so the coloured ones are drawn on top.
    order = [index for index in range(count) if index not in colour_of] + drawn
    return drawn, colour_of, order


def _trial_legend(ax: Any, results: Sequence[Any], drawn: Sequence[int], colour_of: dict[int, Any]) -> None:
    from matplotlib.lines import Line2D

    count = len(results)
    handles = [
        Line2D([], [], color=colour_of[index], linestyle="-" if results[index].converged else "--",
               label=f"trial {index}" + ("" if results[index].converged else " (not converged)"))
        for index in drawn
    ]
    if count > len(drawn):
        handles.append(Line2D([], [], color=_GREY, label=f"the other {count - len(drawn)} trials"))
    ax.legend(handles=handles, fontsize=7.5, loc="best", ncol=2 if len(handles) > 5 else 1, framealpha=0.8)


def _drawn_grasps(surface: Surface, results: Sequence[Any], drawn: Sequence[int], hand: Any, hand_trial: int) -> list[dict[str, Any]]:
    """The grasp dicts of :func:`~graspqp.app.scene.draw_grasps` for the drawn trials."""
    grasps = []
    for index in drawn:
        result = results[index]
        start = surface.query(result.trajectory[0])
        grasp = {
            "initial_contacts": start.contact,
            "final_contacts": result.contacts,
            "final_normals": result.normals,
            "paths": contact_paths(surface, result.trajectory),
        }
        if hand is not None and index == hand_trial and result.configuration is not None:
            grasp["configuration"] = result.configuration[-1]
        grasps.append(grasp)
    return grasps


def _view_title(surface: Surface, label: str, count: int, drawn: Sequence[int], hand: Any, hand_trial: int) -> str:
    if count == 1:
        shown = "trial 0"
    elif count > len(drawn):
        shown = f"the {len(drawn)} coloured trials of {count}"
    else:
        shown = f"{count} trials"
    if hand is not None:
        shown += f"; gripper of trial {hand_trial} at the end"
    name = f"{label}: {surface.describe()}" if label else surface.describe()
    return f"{name}\n{shown}: start → end"


def plot_refinement(
    path: str | os.PathLike[str],
    surface: Surface,
    results: Sequence[Any],
    *,
    tol: float,
    title: str = "",
    label: str = "",
    hand: Any = None,
    hand_trial: int = 0,
) -> None:
    """Write the residual curves and the 3-D view of refinement ``results`` as one PNG.

    The first :data:`MAX_DRAWN_TRIALS` trials (and ``hand_trial``) get a colour each, the
    same in both panels, and are drawn in the 3-D view; further trials are grey curves.

    Args:
        path: PNG file to write (written as given: callers wanting atomicity pass a
            temporary path).
        surface: the surface the results were refined on.
        results: :class:`~graspqp.refine.RefineResult` per trial.
        tol: convergence tolerance (drawn as a line).
        title: figure title.
        label: the object's name (e.g. the bundled mesh name), shown above the 3-D view.
        hand: the hand used, or None for free contacts.
        hand_trial: the trial whose hand is drawn, at its final configuration (one hand
            keeps the view readable).
    """
    from matplotlib.figure import Figure

    drawn, colour_of, order = _trial_palette(len(results), hand, hand_trial)
    colors = [colour_of.get(index, _GREY) for index in order]
    converged = [bool(results[index].converged) for index in order]
    # Fixed margins: constrained layout would measure the 3-D axes' ticks, doubling the time.
    figure = Figure(figsize=(13.5, 6.6))
    grid = figure.add_gridspec(2, 2, width_ratios=(1.0, 1.2), left=0.065, right=0.985, bottom=0.08, top=0.88, wspace=0.08, hspace=0.08)
    force_ax = figure.add_subplot(grid[0, 0])
    moment_ax = figure.add_subplot(grid[1, 0], sharex=force_ax)
    view = figure.add_subplot(grid[:, 1], projection="3d")
    _residual_panel(force_ax, [results[i].history[:, 0] for i in order], converged, colors, tol, "‖f‖  (force residual)")
    _residual_panel(moment_ax, [results[i].history[:, 1] for i in order], converged, colors, tol, "‖m‖ / L  (moment residual)")
    moment_ax.set_xlabel("iteration" + _iteration_limit(moment_ax, results))
    force_ax.tick_params(labelbottom=False)
    _trial_legend(force_ax, results, drawn, colour_of)
    grasps = _drawn_grasps(surface, results, drawn, hand, hand_trial)
    draw_grasps(view, surface, grasps, [colour_of[index] for index in drawn], hand=hand)
    grasp_legend(view)
    view.set_title(_view_title(surface, label, len(results), drawn, hand, hand_trial), fontsize=10)
    if title:
        figure.suptitle(title, fontsize=12)
    _save(figure, path)


def plot_grasp(
    path: str | os.PathLike[str],
    surface: Surface,
    contacts: NDArray[np.float64],
    normals: NDArray[np.float64],
    *,
    given: NDArray[np.float64] | None = None,
    mu: float | None = None,
    title: str = "",
    label: str = "",
) -> None:
    """Write a 3-D view of one grasp: contacts, outward normals and (with ``mu``) friction cones.

    The ``given`` points, if any, are drawn hollow and joined to the contacts they were
    projected to.
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 6.6))
    figure.subplots_adjust(left=0.02, right=0.95, bottom=0.04, top=0.9)
    view = figure.add_subplot(1, 1, 1, projection="3d")
    grasp: dict[str, Any] = {"final_contacts": contacts, "final_normals": normals}
    if given is not None:
        grasp["initial_contacts"] = given
        grasp["paths"] = [np.stack([point, contact]) for point, contact in zip(given, contacts)]
    color = trial_colors(1)[0]
    draw_grasps(view, surface, [grasp], [color])
    if mu is not None and mu > 0:
        draw_friction_cones(view, contacts, normals, mu, 0.25 * surface.characteristic_length, color)
    grasp_legend(view, ("given point", "projection onto the object", "contact"), cones=mu is not None and mu > 0)
    name = f"{label}: {surface.describe()}" if label else surface.describe()
    view.set_title(f"{name}\n{title}" if title else name, fontsize=10)
    _save(figure, path)
