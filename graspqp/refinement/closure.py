"""Judging refined grasps: the batched verdicts under one :class:`~graspqp.closure.ClosureSettings`.

The one place the refinement package imports the friction model from (its other modules
import it from here).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..closure.settings import ClosureSettings
from ..surfaces.base import Surface
from .result import RefineResult

__all__ = ["ClosureSettings", "evaluate_closure", "grasp_closure"]


def grasp_closure(
    surface: Surface, contacts: NDArray[np.float64], normals: NDArray[np.float64], settings: ClosureSettings
) -> tuple[Any, Any]:
    """Force-closure verdicts and Ferrari–Canny ε of (B, k, 3) grasps on ``surface``, one batched call each.

    Judged at the physical contacts with torques about the surface's centroid over its
    characteristic length, as every refined grasp is.

    Returns:
        (:class:`~graspqp.closure.ForceClosureBatch`, :class:`~graspqp.closure.QualityBatch`),
        indexable per grasp.
    """
    from ..closure import ferrari_canny_batch, force_closure_batch

    where = dict(center=surface.centroid, characteristic_length=surface.characteristic_length)
    return (force_closure_batch(contacts, normals, settings, **where),
            ferrari_canny_batch(contacts, normals, settings, **where))


def evaluate_closure(surface: Surface, results: Sequence[RefineResult], settings: ClosureSettings) -> None:
    """Fill ``closure`` and ``quality`` of each result in place (:func:`grasp_closure` of their final grasps)."""
    points = np.stack([result.contacts for result in results])
    normals = np.stack([result.normals for result in results])
    verdicts, qualities = grasp_closure(surface, points, normals, settings)
    for index, result in enumerate(results):
        result.closure = verdicts[index]
        result.quality = qualities[index]
