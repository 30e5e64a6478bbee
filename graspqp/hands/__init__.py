"""Hands: configurations, fingertip Jacobians, bounds and collision bodies for the step QP."""

from .base import BODY_KINDS, Body, Hand
from .free import FreeContacts
from .gripper import TwoFingerGripper

__all__ = ["BODY_KINDS", "Body", "FreeContacts", "Hand", "TwoFingerGripper"]
