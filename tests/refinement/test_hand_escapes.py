"""Hand restarts: the joined record of a trial's attempts, and the restart rule within one budget."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import TwoFingerGripper
from graspqp.limits import default_limits
from graspqp.refinement import hand_escapes
from graspqp.refinement.antipodal_pairs import antipodal_pairs
from graspqp.refinement.hand_escapes import RESTART_BACKEND, join_attempts, refine_hand_with_restarts
from graspqp.refinement.starts import clear_gripper_starts

GRIPPER = TwoFingerGripper()
RADIUS = 0.04


@pytest.fixture(scope="module")
def scene():
    sphere = gq.Sphere(RADIUS, center=(0.0, 0.0, RADIUS), fingertip_radius=GRIPPER.fingertip_radius)
    limits = default_limits(GRIPPER, sphere, table_height=0.0)
    starts = clear_gripper_starts(sphere, GRIPPER, 2, seed=4, table_height=0.0)
    return sphere, limits, starts


def _run(scene, starts, steps):
    sphere, limits, _ = scene
    return gq.refine_batch(sphere, starts, "approximate", hand=GRIPPER, limits=limits, max_steps=steps, closure=None,
                           restarts=0)


def test_a_restart_is_one_iteration_and_an_escape(scene):
    sphere, _, starts = scene
    first = _run(scene, starts[:1], 4)[0]
    pool = antipodal_pairs(sphere, GRIPPER, 1, seed=0, table_height=0.0).configurations
    second = _run(scene, pool, 6)[0]
    joined = join_attempts([first, second], [False, True])
    assert joined.steps == first.steps + 1 + second.steps
    assert joined.history.shape == (joined.steps + 1, 2)
    assert joined.trajectory.shape[0] == joined.configuration.shape[0] == joined.steps + 1
    assert joined.outcome.escape_steps == (first.steps + 1,) and joined.outcome.escapes == 1
    assert np.array_equal(joined.configuration[first.steps + 1], pool[0])  # the restart's start row
    records = joined.step_records
    assert records.solves == joined.steps and records.backend[first.steps] == RESTART_BACKEND
    assert records.binding[first.steps] == () and records.slack[first.steps] == {}
    best = joined.best
    assert best.merit == min(first.best.merit, second.best.merit)
    assert max(joined.history[best.step]) == pytest.approx(best.merit)  # the step counts in the joined run
    assert joined.status == second.status and joined.final.step == joined.steps


def test_a_continuation_adds_no_iteration(scene):
    first = _run(scene, scene[2][:1], 3)[0]
    second = _run(scene, first.configuration[-1:], 5)[0]
    joined = join_attempts([first, second], [False, False])
    assert joined.steps == first.steps + second.steps and joined.outcome.escapes == 0
    assert joined.history.shape == (joined.steps + 1, 2)
    assert np.array_equal(joined.history[first.steps + 1:], second.history[1:])
    assert joined.step_records.solves == joined.steps


def test_no_restarts_is_refine_batch(scene):
    sphere, limits, starts = scene
    plain = gq.refine_batch(sphere, starts, "approximate", hand=GRIPPER, limits=limits, max_steps=40, restarts=0)
    again = refine_hand_with_restarts(sphere, starts, "approximate", hand=GRIPPER, limits=limits, table_height=0.0,
                                      max_steps=40, restarts=0)
    for a, b in zip(plain, again):
        assert a.status == b.status and a.steps == b.steps and np.array_equal(a.history, b.history)
        assert (a.closure is None) == (b.closure is None)


def test_restarted_trials_stay_within_the_budget(scene, monkeypatch):
    sphere, limits, starts = scene
    # Treat a budget end as a stall, so the short attempts restart (a real stall needs a long run).
    monkeypatch.setattr(hand_escapes, "RESTARTED", hand_escapes.RESTARTED | {"max_steps"})
    results = refine_hand_with_restarts(sphere, starts, "approximate", hand=GRIPPER, limits=limits, table_height=0.0,
                                        max_steps=12, restarts=2, attempt_steps=4)
    for result in results:
        assert result.steps <= 12 and result.history.shape == (result.steps + 1, 2)
        assert result.outcome.escapes >= 1 and result.step_records.solves == result.steps
        for step in result.outcome.escape_steps:
            assert result.step_records.backend[step - 1] == RESTART_BACKEND


def test_no_reachable_pair_means_no_restart(monkeypatch):
    small = gq.Sphere(0.008, center=(0.0, 0.0, 0.008), fingertip_radius=GRIPPER.fingertip_radius)
    limits = default_limits(GRIPPER, small)
    outer = 0.008 + GRIPPER.fingertip_radius
    start = GRIPPER.from_contacts([-outer, 0.0, 0.008], [outer * np.cos(0.4), outer * np.sin(0.4), 0.008],
                                  approach=[0.0, 0.0, -1.0])  # a pinch 0.4 rad off the antipodal line
    monkeypatch.setattr(hand_escapes, "RESTARTED", hand_escapes.RESTARTED | {"max_steps"})
    result = refine_hand_with_restarts(small, start[None], "approximate", hand=GRIPPER, limits=limits,
                                       table_height=0.0, max_steps=10, restarts=2, attempt_steps=4)[0]
    assert not result.converged and result.steps == 10  # continued to the budget
    assert result.outcome.escapes == 0 and RESTART_BACKEND not in result.step_records.backend  # never re-placed


def test_an_attempt_that_cannot_move_is_not_continued(monkeypatch):
    small = gq.Sphere(0.008, center=(0.0, 0.0, 0.008), fingertip_radius=GRIPPER.fingertip_radius)
    outer = 0.008 + GRIPPER.fingertip_radius
    start = GRIPPER.from_contacts([-outer, 0.0, 0.008], [outer, 0.0, 0.008], approach=[0.0, 0.0, -1.0])
    # An open status reached in 0 steps (here: converged at the start, declared open) must end the trial.
    monkeypatch.setattr(hand_escapes, "OPEN", hand_escapes.OPEN | {"converged"})
    result = refine_hand_with_restarts(small, start[None], "approximate", hand=GRIPPER,
                                       limits=default_limits(GRIPPER, small), max_steps=10, restarts=0)[0]
    assert result.steps == 0 and result.converged
