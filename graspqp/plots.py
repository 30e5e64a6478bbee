"""Old home of the ``mesh-grasp`` figures, kept for one release: use :mod:`graspqp.app.plots`."""

from __future__ import annotations

from .app.plots import MAX_DRAWN_TRIALS, display_mesh, plot_grasp, plot_refinement

__all__ = ["plot_refinement", "plot_grasp", "display_mesh", "MAX_DRAWN_TRIALS"]
