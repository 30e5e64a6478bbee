"""Tests of graspqp.limits; the shared scene: a towel roll and a side grasp of it."""

from __future__ import annotations

import numpy as np

from graspqp.hands import TwoFingerGripper
from graspqp.surfaces import Cylinder

RHO = 0.0125


def towel_roll() -> Cylinder:
    return Cylinder(0.05, 0.20, RHO, center=(0.0, 0.0, 0.10))


def side_grasp(gripper: TwoFingerGripper, height: float = 0.1, approach=(0.0, -1.0, 0.0)) -> np.ndarray:
    r = 0.05 + RHO
    return gripper.from_contacts([r, 0.0, height], [-r, 0.0, height], approach=approach)
