"""The QP stepper along whole runs: limits hold, violated limits are relaxed and reported, failures stop a trial."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.limits import CollisionLimit, JointLimit, ObjectObstacle, StepLimit, TablePlane, default_limits
from graspqp.optim import QPProblem
from graspqp.solvers.base import Backend, BackendAnswer


def test_limits_hold_along_gripper_trajectories(roll, roll_starts):
    gripper = TwoFingerGripper()
    limits = default_limits(gripper, roll, table_height=0.0)
    joint, step_limit, collision = limits
    bound = step_limit.bounds(gripper)
    low, high = gripper.aperture_range
    results = gq.refine_batch(roll, np.stack(roll_starts(gripper)), "approximate", hand=gripper, limits=limits,
                              max_steps=400, closure=None)
    for q in roll_starts(gripper):
        for name, distance in collision.clearances(gripper, q).items():
            assert distance >= collision.safety_distance[name.split("/")[0].rstrip("12")]
    for result in results:
        assert result.status in ("converged", "max_steps")
        configs = result.configuration
        assert np.all(configs[:, 6] >= low - 1e-9) and np.all(configs[:, 6] <= high + 1e-9)
        steps = np.array([gripper.difference(b, a) for a, b in zip(configs[:-1], configs[1:])])
        assert np.all(np.abs(steps) <= bound + 1e-9)
        for config in configs:
            for name, distance in collision.clearances(gripper, config).items():
                kind = name.split("/")[0].rstrip("12")
                margin = collision.safety_distance[kind]
                # Linear rows are met to solver tolerance; the distance itself may drop below
                # the margin by the linearization error of one step (second order), far
                # less than the margin.
                assert distance >= margin - 2e-4, (name, distance)
        assert result.step_records.max_slack == 0.0
    assert any(r.converged for r in results)


def test_collision_limit_is_what_keeps_the_palm_clear(roll):
    """The same start with and without the collision limit: without it a link enters the roll."""
    gripper = TwoFingerGripper()
    radius = roll.radius + roll.fingertip_radius
    q = gripper.from_contacts([0.0, 0.02, 0.2 + roll.fingertip_radius], [0.0, -radius, 0.1], approach=[0.0, -0.2, -1.0])
    watcher = CollisionLimit([ObjectObstacle(roll), TablePlane(0.0)])
    assert min(watcher.clearances(gripper, q).values()) > 0
    free = gq.refine(roll, q, "approximate", hand=gripper, limits=[JointLimit(), StepLimit(0.02)], max_steps=600,
                     closure=None)
    limited = gq.refine(roll, q, "approximate", hand=gripper, limits=[JointLimit(), StepLimit(0.02), watcher],
                        max_steps=600, closure=None)

    def worst(result):
        return min(min(v for k, v in watcher.clearances(gripper, c).items()) for c in result.configuration)

    assert worst(free) < 0
    assert worst(limited) > 0


@pytest.mark.parametrize("rule", ["fixed", "trust"])
def test_aperture_smaller_than_the_object(rule):
    """The fingertips cannot span the sphere: the aperture holds, the grasp reports it and stops converging.

    The fixed rule (the behaviour before issue 9) reports the budget end as "max_steps"; the
    trust rule (the default) says which limit held it."""
    sphere = gq.Sphere(0.05)
    hand = FreeContacts(2, aperture_range=(0.0, 0.06))
    start = sphere.project(np.array([[0.04, 0.03, 0.0], [0.04, 0.0, 0.03]]))  # 4.2 cm apart
    assert np.linalg.norm(start[0] - start[1]) < 0.06
    result = gq.refine(sphere, start.ravel(), "exact", hand=hand, limits=default_limits(hand, sphere), max_steps=300,
                       closure=None, step_rule=rule)
    if rule == "fixed":
        assert not result.converged and result.status in ("max_steps", "off_surface")
    else:
        assert result.status == "held_by_limit" and "aperture:max" in result.outcome.held_by
    apertures = [hand.aperture(c) for c in result.configuration]
    assert max(apertures) <= 0.06 + 1e-9
    assert "aperture:max" in result.step_records.binding[-1]
    assert result.step_records.max_slack == 0.0


@pytest.mark.parametrize("rule", ["fixed", "trust"])
def test_palm_pushed_into_the_table(roll, rule):
    """A palm that starts below the table: no solver exception; slack reported; it rises step by step.

    Under the trust rule (the default) a budget end with the table binding says so."""
    gripper = TwoFingerGripper()
    radius = roll.radius + roll.fingertip_radius
    # Grasp low from below: the palm is under the table top.
    q = gripper.from_contacts([radius, 0.0, 0.03], [radius * np.cos(2.5), radius * np.sin(2.5), 0.05],
                              approach=[0.0, 0.0, 1.0])
    table = TablePlane(0.0)
    limit = CollisionLimit([table])
    assert limit.clearances(gripper, q)["palm/table"] < -0.1
    result = gq.refine(roll, q, "approximate", hand=gripper,
                       limits=[JointLimit(), StepLimit(length=0.01, angle=0.1), limit], max_steps=60, closure=None,
                       step_rule=rule)
    if rule == "fixed":
        assert result.status in ("converged", "max_steps", "off_surface")
    else:
        assert result.status in ("converged", "held_by_limit", "max_steps", "off_surface")
        if result.status == "held_by_limit":
            assert any(label.startswith("collision:palm/table") for label in result.outcome.held_by)
    records = result.step_records
    assert records.stepper_status == "running"
    assert records.slack_steps > 0
    assert any(label.startswith("collision:palm/table") for label in records.slack[0])
    heights = [limit.clearances(gripper, c)["palm/table"] for c in result.configuration]
    assert heights[-1] > heights[0] + 0.05


class _BrokenBackend(Backend):
    """Returns a point that fails every re-check."""

    name = "broken"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        return BackendAnswer(x=np.full(problem.n, 1e3), status="solved")

    def reset(self) -> None:
        pass


def test_solver_failure_stops_the_trial_with_a_status(roll, roll_starts):
    from graspqp.solvers import QPSolver

    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    result = gq.refine(roll, q, "approximate", hand=gripper, limits=[JointLimit()],
                       solver=QPSolver([_BrokenBackend()]), max_steps=50, closure=None)
    assert result.status == "solver_failed" and not result.converged
    assert result.steps == 0 and result.history.shape == (1, 2)
    assert "re-check" in result.step_records.message
    assert result.step_records.stepper_status == "solver_failed" and result.step_records.stopped_at == 0
    assert np.allclose(result.configuration[-1], q)
