"""Judging refined grasps: the batched verdicts under one :class:`~graspqp.closure.ClosureSettings`.

The one place the refinement package imports the friction model from (its other modules
import it from here).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import as_instance
from ..closure.settings import ClosureSettings
from ..errors import InvalidInputError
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

    as_instance(surface, Surface, "surface")
    as_instance(settings, ClosureSettings, "settings")  # the arrays are checked by the closure functions
    where = dict(center=surface.centroid, characteristic_length=surface.characteristic_length)
    return (force_closure_batch(contacts, normals, settings, **where),
            ferrari_canny_batch(contacts, normals, settings, **where))


def evaluate_closure(surface: Surface, results: Sequence[RefineResult], settings: ClosureSettings) -> None:
    """Judge, in place, each result's best feasible grasp and its last iterate (one batched call each).

    Closure is judged only at contacts the hand is making: the best feasible grasp is in contact
    by definition, the last iterate only when every fingertip is within the contact tolerance
    (``final.in_contact``). ``result.closure``/``result.quality`` are the best grasp's verdict;
    a result with no feasible grasp gets None ("not in contact"), never a force-closure verdict
    computed at projections of fingertips that hover off the object or sink into it.
    """
    as_instance(surface, Surface, "surface")
    as_instance(settings, ClosureSettings, "settings")
    if not isinstance(results, (list, tuple)):
        raise InvalidInputError(f"results must be a list of RefineResult, got {type(results).__name__}", "results")
    for result in results:
        as_instance(result, RefineResult, "results")
    grasps = []
    for result in results:
        if result.best is not None:
            grasps.append(result.best)
        final = result.final
        if final is not None and final.in_contact and not (result.best is not None and result.best.step == final.step):
            grasps.append(final)
    if grasps:
        verdicts, qualities = grasp_closure(surface, np.stack([g.contacts for g in grasps]),
                                            np.stack([g.normals for g in grasps]), settings)
        for index, grasp in enumerate(grasps):
            grasp.closure, grasp.quality = verdicts[index], qualities[index]
    for result in results:
        best, final = result.best, result.final
        if final is not None and best is not None and best.step == final.step and final.in_contact:
            final.closure, final.quality = best.closure, best.quality
        result.closure = None if best is None else best.closure
        result.quality = None if best is None else best.quality
