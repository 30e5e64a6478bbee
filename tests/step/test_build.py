"""build_step: the step QP's objective, its box and rows, and its input checks."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError
from graspqp.hands import TwoFingerGripper
from graspqp.limits import default_limits
from graspqp.step import StepSettings, build_relaxation, build_step, build_step_unchecked


def test_build_step_objective_and_rows(roll, roll_starts, sense):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    point, desired = sense(roll, gripper, q)
    limits = default_limits(gripper, roll, table_height=0.0)
    settings = StepSettings(damping=1e-3, normal_gain=0.5)
    problem, metadata = build_step(gripper, q, point, desired, limits, settings=settings)
    J = gripper.jacobian(q)
    target = desired.ravel() - 0.5 * (point.distance[:, None] * point.normal).ravel()
    assert np.allclose(metadata.target, target)
    spin = gripper.null_space(q)
    assert np.allclose(J @ spin, 0.0) and spin.shape == (7, 1)
    assert np.allclose(problem.P, J.T @ J + 1e-3 * np.diag(gripper.step_metric) + 1e-4 * spin @ spin.T)
    assert np.allclose(problem.q, -J.T @ target)
    # Joint and step limits are the box, the collision rows are G.
    step_bound = limits[1].bounds(gripper)
    low, high = gripper.aperture_range
    assert np.allclose(problem.ub[:6], step_bound[:6])
    assert problem.ub[6] == pytest.approx(min(step_bound[6], 0.95 * (high - q[6])))
    assert problem.lb[6] == pytest.approx(max(-step_bound[6], -0.95 * (q[6] - low)))
    expected = limits[2].compute(gripper, q)
    assert problem.row_labels == expected.labels
    assert np.allclose(problem.G, expected.G) and np.allclose(problem.h, expected.h)
    assert metadata.soft_rows == ()  # nothing violated: nothing to relax
    with pytest.raises(InvalidInputError, match="no violated rows"):
        build_relaxation(problem, metadata)


def test_the_unchecked_build_is_the_same_problem(roll, roll_starts, sense):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[1]
    point, desired = sense(roll, gripper, q)
    limits = default_limits(gripper, roll, table_height=0.0)
    checked, checked_metadata = build_step(gripper, q, point, desired, limits)
    fast, fast_metadata = build_step_unchecked(gripper, q, point.normal, point.distance, desired, tuple(limits),
                                               StepSettings())
    assert np.array_equal(checked.P, fast.P) and np.array_equal(checked.q, fast.q)
    assert np.array_equal(checked.G, fast.G) and np.array_equal(checked.h, fast.h)
    assert checked.row_labels == fast.row_labels
    assert np.array_equal(checked_metadata.target, fast_metadata.target)


def test_build_step_rejects_bad_input(roll, roll_starts, sense):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    point, desired = sense(roll, gripper, q)
    with pytest.raises(InvalidInputError, match="desired"):
        build_step(gripper, q, point, desired[:1])
    with pytest.raises(InvalidInputError, match="desired"):
        build_step(gripper, q, point, np.full((2, 3), np.nan))
    with pytest.raises(InvalidInputError, match="surface_point"):
        build_step(gripper, q, roll.query(np.zeros((3, 3))), desired)
    with pytest.raises(InvalidInputError):
        build_step(gripper, q[:6], point, desired)
    with pytest.raises(InvalidInputError, match="limits"):
        build_step(gripper, q, point, desired, ["joint"])
    with pytest.raises(InvalidInputError, match="normal_gain"):
        StepSettings(normal_gain=2.0)
