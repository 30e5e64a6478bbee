"""The Hand interface's fast paths: the unchecked methods return exactly what the checked ones do."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.hands import FreeContacts, TwoFingerGripper


@pytest.mark.parametrize("make", [lambda: FreeContacts(3), TwoFingerGripper], ids=["free", "gripper"])
def test_unchecked_fast_paths_equal_the_checked_methods(make, rng):
    hand = make()
    if isinstance(hand, TwoFingerGripper):
        q = hand.from_contacts([0.05, 0.0, 0.1], [-0.04, 0.03, 0.12], approach=[0.2, 0.1, -1.0])
    else:
        q = rng.normal(size=hand.dof)
    dq = 0.01 * rng.normal(size=hand.dof)
    checked = hand.check_configuration(q)
    assert np.array_equal(hand.jacobian_unchecked(checked), hand.jacobian(q))
    assert np.array_equal(hand.null_space_unchecked(checked), hand.null_space(q))
    assert np.array_equal(hand.integrate_unchecked(checked, dq), hand.integrate(q, dq))
