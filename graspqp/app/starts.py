"""Random starting configurations of the gripper for ``mesh-grasp refine --hand gripper``.

Kept apart, as it is, until start sampling has one home in the refinement package; then this
file goes and the refine command imports it from there.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .exits import EXIT_INPUT, CommandError

__all__ = ["MAX_START_REDRAWS", "gripper_starts"]

#: Redraws allowed per wanted gripper start before giving up (pairs out of the aperture range).
MAX_START_REDRAWS = 50


def gripper_starts(surface: Any, hand: Any, count: int, seed: int) -> np.ndarray:
    """(count, n) random starting configurations of a two-finger hand on ``surface``.

    Fingertip pairs are drawn as for free contacts (``surface.sample(2 * count, rng)``
    with ``rng = numpy.random.default_rng(seed)``); a pair whose distance lies outside the
    hand's aperture range is redrawn from the same generator, so the starts depend on the
    seed alone. The palm is put on the far side of the fingertip line from the object's
    centroid (approach = centroid − midpoint, from above when the midpoint is the
    centroid), so a start does not begin with the palm inside a convex object.

    Raises:
        CommandError: EXIT_INPUT when too few pairs fit the aperture range (object too
            large or too small for the hand).
    """
    low, high = hand.aperture_range
    generator = np.random.default_rng(seed)
    starts: list[np.ndarray] = []
    drawn = 0
    while len(starts) < count:
        if drawn > MAX_START_REDRAWS * count:
            raise CommandError(
                f"only {len(starts)} of {drawn} random fingertip pairs on this object are {low:g}-{high:g} m apart "
                "(the gripper's aperture range); the object is too large or too small for the gripper",
                EXIT_INPUT,
            )
        wanted = count - len(starts)
        pairs = surface.sample(2 * wanted, rng=generator).reshape(wanted, 2, 3)
        drawn += wanted
        for first, second in pairs:
            if not low <= float(np.linalg.norm(second - first)) <= high:
                continue
            approach = surface.centroid - (first + second) / 2.0
            line = (second - first) / np.linalg.norm(second - first)
            if np.linalg.norm(approach - np.dot(approach, line) * line) < 1e-6 * surface.characteristic_length:
                approach = np.array([0.0, 0.0, -1.0])
            try:
                starts.append(hand.from_contacts(first, second, approach=approach))
            except InvalidInputError:
                continue  # approach parallel to the fingertip line: redraw
    return np.stack(starts)
