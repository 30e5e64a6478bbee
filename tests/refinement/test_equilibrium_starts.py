"""Starts on free-contact equilibria for three-contact hands: placed where reachable, the rest reported; seeded."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import graspqp as gq
from graspqp.hands import barrett_hand
from graspqp.limits import CollisionLimit, ObjectObstacle, TablePlane
from graspqp.refinement import settled_starts
from graspqp.refinement.equilibrium_starts import APPROACH_TOLERANCE, DRIVEN_SLACK, equilibrium_starts


@pytest.fixture(scope="module")
def three():
    return barrett_hand(3)


def test_the_towel_roll_equilibria_are_placed_clear_and_by_seed(three):
    from graspqp.bench import towel_roll_surface

    roll = towel_roll_surface(three)
    found = equilibrium_starts(roll, three, 2, seed=1, table_height=0.0)
    assert found.configurations.shape == (2, three.dof) and found.placed >= 1
    watcher = CollisionLimit([ObjectObstacle(roll), TablePlane(0.0)])
    settled = settled_starts(roll, three, 2, seed=1, table_height=0.0)
    moved = [q for q, s in zip(found.configurations, settled) if not np.array_equal(q, s)]
    assert len(moved) == found.placed
    for q in moved:
        assert np.max(np.abs(roll.signed_distance(three.fingertips(q)))) <= APPROACH_TOLERANCE
        assert three.within_bounds(q, tol=1e-9)
        assert min(watcher.clearances(three, q, exact=False).values()) >= 0.001 - DRIVEN_SLACK
        # At the placement the free law has (nearly) nothing left to do.
        result = gq.refine_batch(roll, three.fingertips(q)[None], "exact", max_steps=1, closure=None)[0]
        assert result.history[0, 0] < 1e-2
    again = equilibrium_starts(roll, three, 2, seed=1, table_height=0.0)
    np.testing.assert_array_equal(found.configurations, again.configurations)


def test_equilibria_the_hand_cannot_reach_keep_the_settled_starts_and_say_why(three):
    """Table through the sphere's centre: every 3-contact equilibrium (a great circle) has a contact below it."""
    sphere = gq.Sphere(0.05, fingertip_radius=three.fingertip_radius)
    found = equilibrium_starts(sphere, three, 2, seed=0, table_height=0.0)
    np.testing.assert_array_equal(found.configurations, settled_starts(sphere, three, 2, seed=0, table_height=0.0))
    assert found.placed == 0 and found.above_table == 0
    assert len(found.reasons) == found.equilibria >= 1
    assert all("below the table" in reason for reason in found.reasons)


def test_the_reach_survey_counts_what_it_places_and_is_seeded(three):
    from graspqp.bench import towel_roll_surface
    from graspqp.refinement.equilibrium_reach import equilibrium_reach

    roll = towel_roll_surface(three)
    survey = equilibrium_reach(roll, three, 3, seed=2, table_height=0.0)
    assert survey.draws == 3 and survey.placed <= survey.above_table <= survey.equilibria <= 3
    assert len(survey.best_slack) == survey.above_table - survey.placed
    assert all(slack < 0.0 for slack in survey.best_slack)
    assert equilibrium_reach(roll, three, 3, seed=2, table_height=0.0) == survey
