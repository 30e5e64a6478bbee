"""default_limits: which limits a hand gets."""

from __future__ import annotations

from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.limits import default_limits

from . import towel_roll


def test_default_limits():
    gripper = TwoFingerGripper()
    limits = default_limits(gripper, towel_roll(), table_height=0.0)
    kinds = [type(limit).__name__ for limit in limits]
    assert kinds == ["JointLimit", "StepLimit", "CollisionLimit"]
    assert [type(o).__name__ for o in limits[2].obstacles] == ["ObjectObstacle", "TablePlane"]
    free = default_limits(FreeContacts(2, aperture_range=(0.0, 0.1)), towel_roll())
    assert [type(limit).__name__ for limit in free] == ["JointLimit", "StepLimit", "ApertureLimit"]
    assert len(default_limits(gripper, towel_roll(), 0.0, collisions=False)) == 2
