"""Limits of the step QP: linear rows G Δq ≤ h on a hand's step, each row labelled."""

from __future__ import annotations

from typing import Any

from .aperture import ApertureLimit
from .base import Box, Constraint, Limit
from .collision import (
    DEFAULT_SAFETY_DISTANCE,
    CollisionLimit,
    ObjectObstacle,
    Obstacle,
    Proximity,
    TablePlane,
)
from .joints import JointLimit, StepLimit

__all__ = [
    "ApertureLimit",
    "Box",
    "CollisionLimit",
    "Constraint",
    "DEFAULT_SAFETY_DISTANCE",
    "JointLimit",
    "Limit",
    "ObjectObstacle",
    "Obstacle",
    "Proximity",
    "StepLimit",
    "TablePlane",
    "default_limits",
]


def default_limits(
    hand: Any,
    surface: Any = None,
    table_height: float | None = None,
    *,
    collisions: bool = True,
) -> list[Limit]:
    """The usual limits for ``hand``:

    * :class:`JointLimit` (the hand's configuration bounds) and :class:`StepLimit`
      (0.2 L per length coordinate with L the surface's characteristic length, 0.02 m
      without a surface; 0.2 rad per angle);
    * :class:`ApertureLimit` when the hand has an aperture range that is not already one
      of its bounded coordinates (free contacts);
    * with ``collisions``: a :class:`CollisionLimit` against the object of ``surface``
      (for hands with a palm or links) and a :class:`TablePlane` at ``table_height`` (for
      every hand body, fingertips included), for whichever of the two is given.

    Raises:
        InvalidInputError: a ``hand`` that is not a :class:`graspqp.hands.Hand`, or a
            ``surface`` that is not a :class:`graspqp.surfaces.Surface` (or None).
    """
    from ..errors import InvalidInputError
    from ..hands.base import Hand
    from ..surfaces.base import Surface

    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
    if surface is not None and not isinstance(surface, Surface):
        raise InvalidInputError(f"surface must be a Surface or None, got {type(surface).__name__}", "surface")
    # Step bounds well above the law's own per-step move (0.05 L by default), so that they
    # only catch outliers: 0.2 L per length coordinate, 0.2 rad per angle.
    length = 0.2 * float(surface.characteristic_length) if surface is not None else 0.02
    limits: list[Limit] = [JointLimit(), StepLimit(length=length, angle=0.2)]
    if hand.aperture_range is not None and "aperture" not in hand.coordinate_names:
        limits.append(ApertureLimit())
    if collisions:
        obstacles: list[Obstacle] = []
        if surface is not None and hand.bodies(_any_configuration(hand)):
            obstacles.append(ObjectObstacle(surface))
        if table_height is not None:
            obstacles.append(TablePlane(table_height))
        if obstacles:
            limits.append(CollisionLimit(obstacles))
    return limits


def _any_configuration(hand: Any):
    import numpy as np

    q = np.zeros(hand.dof)
    if "aperture" in hand.coordinate_names:
        q[hand.coordinate_names.index("aperture")] = hand.aperture_range[0]
    return q
