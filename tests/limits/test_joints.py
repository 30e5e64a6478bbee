"""Joint and step limits: exact rows and clipping."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError
from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.limits import JointLimit, StepLimit

from . import side_grasp


def test_joint_limit_rows_are_the_scaled_bounds():
    gripper = TwoFingerGripper(workspace=([-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]))
    q = gripper.configuration([0.2, -0.3, 0.5], np.zeros(3), 0.05)
    constraint = JointLimit(gain=0.5).compute(gripper, q)
    rows = dict(zip(constraint.labels, zip(constraint.G, constraint.h)))
    low, high = gripper.aperture_range
    assert rows["joint:aperture:max"][1] == pytest.approx(0.5 * (high - 0.05))
    assert rows["joint:aperture:min"][1] == pytest.approx(0.5 * (0.05 - low))
    assert rows["joint:z:min"][1] == pytest.approx(0.25)
    assert np.array_equal(rows["joint:x:max"][0], np.eye(7)[0])
    assert np.array_equal(rows["joint:x:min"][0], -np.eye(7)[0])
    # Rotations are unbounded: no rows for them.
    assert not any(label.startswith("joint:w") for label in constraint.labels)
    assert not constraint.softenable.any()


def test_joint_limit_outside_bounds_keeps_zero_step_feasible():
    gripper = TwoFingerGripper()
    low, _ = gripper.aperture_range
    q = gripper.configuration([0, 0, 0], np.zeros(3), low)
    q[6] = low - 0.01  # already closed too far (e.g. a bad start)
    constraint = JointLimit().compute(gripper, q)
    assert np.all(constraint.h >= 0)
    index = constraint.labels.index("joint:aperture:min")
    assert constraint.h[index] == 0.0  # may not close further, not forced to open


def test_joint_limit_rejects_bad_gain():
    with pytest.raises(InvalidInputError):
        JointLimit(gain=1.5)
    with pytest.raises(InvalidInputError):
        JointLimit(gain=0.0)


def test_step_limit_uses_lengths_and_angles():
    gripper = TwoFingerGripper()
    limit = StepLimit(length=0.01, angle=0.1)
    assert np.allclose(limit.bounds(gripper), [0.01] * 3 + [0.1] * 3 + [0.01])
    constraint = limit.compute(gripper, side_grasp(gripper))
    assert constraint.rows == 14
    dq = np.array([0.01, -0.01, 0.0, 0.1, -0.1, 0.0, 0.01])
    assert np.all(constraint.G @ dq <= constraint.h + 1e-15)
    assert np.any(constraint.G @ (1.01 * dq) > constraint.h)
    assert np.allclose(StepLimit(0.3).bounds(FreeContacts(2)), 0.3)
    with pytest.raises(InvalidInputError, match="entries"):
        StepLimit([0.1, 0.2]).bounds(gripper)
    with pytest.raises(InvalidInputError):
        StepLimit(-1.0)


def test_step_limit_box_is_made_once_per_hand():
    gripper, other = TwoFingerGripper(), TwoFingerGripper()
    limit = StepLimit(length=0.01, angle=0.1)
    q = side_grasp(gripper)
    first = limit.box(gripper, q)
    assert limit.box(gripper, q) is first and not first.upper.flags.writeable
    assert np.allclose(first.upper, [0.01] * 3 + [0.1] * 3 + [0.01]) and np.allclose(first.lower, -first.upper)
    assert limit.box(other, q) is not first  # another hand: made again
