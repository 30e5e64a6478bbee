"""Aperture limits: the fingertips may spread neither too far nor too close."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError
from .base import Constraint, Limit, labelled_rows

__all__ = ["ApertureLimit"]

Array = NDArray[np.float64]


class ApertureLimit(Limit):
    """a_min ≤ a(q) + ∇a·Δq ≤ a_max, the linearized aperture after the step:

        ∇a·Δq ≤ a_max − a(q)       label ``"aperture:max"``
        −∇a·Δq ≤ a(q) − a_min      label ``"aperture:min"``

    Soft: when the hand is already outside the range (h < 0) the step QP relaxes these rows
    by the least amount the step limits force (:mod:`graspqp.step`) rather than fail, and
    reports that slack.

    Args:
        aperture_range: (a_min, a_max) in metres; default the hand's own
            :attr:`~graspqp.hands.Hand.aperture_range` (a hand without one is refused).
    """

    name = "aperture"
    softenable = True

    def __init__(self, aperture_range: tuple[float, float] | None = None) -> None:
        if aperture_range is not None:
            try:
                low, high = (float(v) for v in aperture_range)
            except (TypeError, ValueError):
                raise InvalidInputError(
                    f"aperture_range must be (a_min, a_max) in metres, got {aperture_range!r}", "aperture_range"
                ) from None
            if not (np.isfinite(low) and np.isfinite(high) and 0.0 <= low < high):
                raise InvalidInputError(f"aperture_range needs 0 <= a_min < a_max, got ({low}, {high})", "aperture_range")
            aperture_range = (low, high)
        self.aperture_range = aperture_range

    def range_for(self, hand) -> tuple[float, float]:
        """(a_min, a_max) used for ``hand``."""
        chosen = self.aperture_range if self.aperture_range is not None else hand.aperture_range
        if chosen is None:
            raise InvalidInputError(
                f"{hand.describe()} has no aperture range; give ApertureLimit((a_min, a_max))", "aperture_range"
            )
        return chosen

    def compute(self, hand, q: Array) -> Constraint:
        low, high = self.range_for(hand)
        value = hand.aperture(q)
        gradient = hand.aperture_gradient(q)
        rows = [("aperture:max", gradient, high - value), ("aperture:min", -gradient, value - low)]
        return labelled_rows(rows, hand.dof, softenable=True, info={"aperture": value})

    def __repr__(self) -> str:
        return f"ApertureLimit({self.aperture_range})"
