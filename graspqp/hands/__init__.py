"""Hands: configurations, fingertip Jacobians, bounds and collision bodies for the step QP.

:class:`ModelHand` (hands from MJCF/URDF models, through MuJoCo) and the bundled Barrett-like
hand are loaded lazily: importing this package never needs MuJoCo.
"""

from typing import Any

from .base import BODY_KINDS, Body, Hand
from .free import FreeContacts
from .gripper import TwoFingerGripper

__all__ = ["BODY_KINDS", "Body", "FreeContacts", "Hand", "ModelHand", "TwoFingerGripper", "barrett_hand"]


def __getattr__(name: str) -> Any:
    if name == "ModelHand":
        from .model import ModelHand

        return ModelHand
    if name == "barrett_hand":
        from .barrett import barrett_hand

        return barrett_hand
    raise AttributeError(f"module 'graspqp.hands' has no attribute {name!r}")
