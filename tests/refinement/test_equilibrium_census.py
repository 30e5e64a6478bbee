"""The equilibrium census: recorded scans where the gripper on a table can hold no equilibrium, and one where it can."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.bench import scan_surface
from graspqp.errors import InvalidInputError
from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.limits import CollisionLimit, ObjectObstacle, TablePlane
from graspqp.refinement import equilibrium_census
from graspqp.refinement.starts import clearance_slack, object_base_height

GRIPPER = TwoFingerGripper()


def _census(name, starts):
    surface = scan_surface(name, GRIPPER.fingertip_radius)
    table = object_base_height(surface)
    return surface, table, equilibrium_census(surface, GRIPPER, table, starts=starts, seed=1)


def test_a_sponge_lying_flat_has_its_pinches_below_the_table_reach():
    # 026_sponge, 19 mm thick: its side pinches are at fingertip-centre heights < 9 mm, a 12.5 mm
    # fingertip 1 mm clear of the table needs >= 13.5 mm.
    _, _, census = _census("026_sponge", 6)
    assert census.converged == census.below_table > 0 and census.reachable == 0
    assert census.highest_low_centre < census.table_reach == pytest.approx(GRIPPER.fingertip_radius + 0.001)
    assert "below the table reach" in census.reason() and census.as_dict()["reason"] == census.reason()


def test_the_bowls_rim_wall_pinches_are_narrower_than_the_smallest_aperture():
    # 024_bowl: pinches across its 1-4 mm rim wall need 26-29.5 mm between fingertip centres; a_min = 30 mm.
    _, _, census = _census("024_bowl", 6)
    assert census.reachable == 0 and census.outside_aperture > 0
    assert census.apertures[1] < GRIPPER.aperture_range[0]
    assert "outside the aperture range" in census.reason()


def test_a_bottle_admits_reachable_equilibria_placed_clear():
    surface, table, census = _census("mustard_bottle", 4)
    assert census.reachable > 0 and census.reason() == ""
    assert census.configurations.shape == (census.reachable, GRIPPER.dof)
    watcher = CollisionLimit([ObjectObstacle(surface), TablePlane(table)])
    for q, pair in zip(census.configurations, census.pairs):
        assert np.allclose(GRIPPER.fingertips(q), pair, atol=1e-9)
        assert clearance_slack(GRIPPER, watcher, q, exact=False) >= 0.0
        assert pair[:, 2].min() - table >= census.table_reach


def test_census_refuses_hands_it_cannot_place():
    surface = scan_surface("mustard_bottle", 0.01)
    with pytest.raises(InvalidInputError):
        equilibrium_census(surface, FreeContacts(2), 0.0)
    with pytest.raises(InvalidInputError):
        equilibrium_census(surface, GRIPPER, 0.0, starts=-1)
