"""Restarts for hands from models (refine_hand_with_restarts with any hand): the pool, determinism, a dead end."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import graspqp as gq
from graspqp.hands import barrett_hand
from graspqp.limits import default_limits
from graspqp.refinement import hand_escapes, settled_starts
from graspqp.refinement.antipodal_pairs import restartable
from graspqp.refinement.hand_escapes import RESTART_BACKEND, refine_hand_with_restarts, restart_pool

#: Trial 0 of benchmarks/towel_roll.py --hand barrett (seed 2010, a top/side start): with collision
#: limits the virtual finger ends on the top rim, finger 3 at its flex minimum, the proximal links
#: on the rim; Φ = 1.1786 from step ~75 on (held_by_limit, 55/58 converged without restarts).
TOWEL_DEAD_END = [0.05985707243600578, -0.11765713613741181, 0.2131163608937349, -2.094993968924723,
                  -0.3406676252663647, 0.43229763710969515, -0.17456356060241784, -0.17456356060241784,
                  -0.17456356060241784]


@pytest.fixture(scope="module")
def three():
    return barrett_hand(3)


def test_the_pool_is_antipodal_pairs_for_two_contacts_and_settled_starts_otherwise(three):
    assert restartable(barrett_hand(2)) and not restartable(three)
    sphere = gq.Sphere(0.05, fingertip_radius=three.fingertip_radius)
    pool = restart_pool(sphere, three, 2, 5, None)
    np.testing.assert_array_equal(pool, restart_pool(sphere, three, 2, 5, None))
    assert pool.shape == (2, three.dof)
    # Its own seed stream: never the trial starts settled_starts(..., seed) draws.
    trial_starts = settled_starts(sphere, three, 2, seed=5)
    assert not np.any(np.all(np.isclose(pool[:, None], trial_starts[None]), axis=-1))


def test_a_three_contact_hand_is_restarted_deterministically_by_seed(three, monkeypatch):
    """With every budget end restarted (patched), each attempt of 6 iterations ends in a re-placement."""
    monkeypatch.setattr(hand_escapes, "RESTARTED", hand_escapes.RESTARTED | {"max_steps"})
    sphere = gq.Sphere(0.05, fingertip_radius=three.fingertip_radius)
    starts = settled_starts(sphere, three, 1, seed=1)
    limits = default_limits(three, sphere)
    run = dict(hand=three, limits=limits, max_steps=14, attempt_steps=6, restarts=1, seed=3, closure=None, tol=1e-12)
    first = refine_hand_with_restarts(sphere, starts, "exact", **run)[0]
    again = refine_hand_with_restarts(sphere, starts, "exact", **run)[0]
    np.testing.assert_array_equal(first.configuration, again.configuration)
    assert first.outcome.escapes == 1 and first.steps == 14
    assert first.step_records.backend[first.outcome.escape_steps[0] - 1] == RESTART_BACKEND
    np.testing.assert_array_equal(first.configuration[first.outcome.escape_steps[0]],
                                  restart_pool(sphere, three, 1, 3, None)[0])
    other = refine_hand_with_restarts(sphere, starts, "exact", **{**run, "seed": 4})[0]
    assert not np.array_equal(other.configuration, first.configuration)


def test_the_towel_roll_dead_end_gets_another_grasp():
    """The recorded Barrett dead end: held at 150 steps; restarted at a reachable antipodal pair, converged."""
    from graspqp.bench import GRIPPER_LAW, towel_roll_surface
    from graspqp.bench.gripper_runs import limit_sets
    from graspqp.limits import ObjectObstacle

    hand = barrett_hand(2)
    surface = towel_roll_surface(hand)
    limits = limit_sets(hand, surface, ObjectObstacle(surface))["with_limits"]
    start = np.array([TOWEL_DEAD_END])
    held = gq.refine_batch(surface, start, GRIPPER_LAW, hand=hand, limits=limits, max_steps=150, closure=None)[0]
    assert held.status == "held_by_limit" and "joint:f3_flex:min" in held.outcome.held_by
    assert held.best.merit > 1.0
    restarted = refine_hand_with_restarts(surface, start, GRIPPER_LAW, hand=hand, limits=limits, table_height=0.0,
                                          max_steps=300, attempt_steps=150, seed=2010, closure=None)[0]
    assert restarted.status == "converged" and restarted.outcome.escapes == 1
    assert restarted.steps <= 300 and restarted.converged
