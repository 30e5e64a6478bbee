"""Fixtures shared by the collision-row tests: the gripper and the bundled mustard bottle scan."""

from __future__ import annotations

import pytest

from graspqp.hands import TwoFingerGripper
from graspqp.limits import ObjectObstacle
from graspqp.surfaces.load import load_surface


@pytest.fixture(scope="module")
def gripper() -> TwoFingerGripper:
    return TwoFingerGripper()


@pytest.fixture(scope="module")
def mustard(gripper):
    return load_surface("mustard_bottle", fingertip_radius=gripper.fingertip_radius)


@pytest.fixture(scope="module")
def obstacle(mustard) -> ObjectObstacle:
    return ObjectObstacle(mustard)
