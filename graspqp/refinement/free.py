"""Free-floating contacts (the paper's Experiment 1): each step moves every contact by Δx*."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import MAX_BATCH, MAX_CONTACTS, as_count, as_float_array, check_finite
from ..errors import InvalidInputError
from .loop import Stepper

__all__ = ["FreeContactStepper", "initial_points"]


def initial_points(initial: ArrayLike) -> NDArray[np.float64]:
    """(B, k, 3) initial contacts from (k, 3) or (B, k, 3) input, k ≥ 2, finite.

    Raises:
        InvalidInputError: non-numeric input, another shape, fewer than two contacts, NaN/inf.
    """
    array = as_float_array(initial, "initial")
    if array.ndim == 2:
        array = array[None]
    if array.ndim != 3 or array.shape[-1] != 3:
        raise InvalidInputError(f"initial contacts must have shape (k, 3) or (B, k, 3), got {array.shape}", "initial")
    if array.shape[1] < 2:
        raise InvalidInputError(f"a grasp needs at least two contacts, got {array.shape[1]}", "initial")
    if array.shape[1] > MAX_CONTACTS:
        raise InvalidInputError(f"at most {MAX_CONTACTS} contacts per grasp (MAX_CONTACTS), got {array.shape[1]}",
                                "initial")
    if array.shape[0] > MAX_BATCH:
        raise InvalidInputError(f"at most {MAX_BATCH} grasps per call (MAX_BATCH), got {array.shape[0]}", "initial")
    check_finite(array, "initial")
    return array


class FreeContactStepper(Stepper):
    """Free-floating contacts: q = the k contact positions, x ← x + Δx*.

    Each step moves every contact by Δx*; the next surface query puts it back on the
    surface (closest point), so no normal correction is needed.
    """

    projects = True

    def __init__(self, contact_count: int) -> None:
        self.contact_count = as_count(contact_count, "contact_count", low=1, high=MAX_CONTACTS)

    def initial_state(self, initial: NDArray[np.float64]) -> NDArray[np.float64]:
        return initial.reshape(initial.shape[0], -1).copy()

    def fingertips(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        return state.reshape(state.shape[0], self.contact_count, 3)

    def advance(self, state, indices, residuals, distance, desired):
        return residuals.points.reshape(state.shape) + desired.reshape(state.shape)
