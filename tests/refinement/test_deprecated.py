"""refine_hand / refine_hand_batch: deprecated wrappers of refine(_batch)(..., hand=...), kept for one release."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import TwoFingerGripper


def test_refine_hand_warns_and_is_refine_with_a_hand(roll, roll_starts):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    with pytest.warns(DeprecationWarning, match="refine_hand"):
        old = gq.refine_hand(roll, gripper, q, "approximate", max_steps=30)
    new = gq.refine(roll, q, "approximate", hand=gripper, max_steps=30, closure=None)
    assert old.steps == new.steps and np.allclose(old.history, new.history)
    assert old.closure is None and old.step_records.binding == new.step_records.binding
    with pytest.warns(DeprecationWarning, match="refine_hand_batch"):
        batch = gq.refine_hand_batch(roll, gripper, np.stack([q, q]), "approximate", max_steps=3)
    assert len(batch) == 2 and all(result.closure is None for result in batch)


def test_refine_hand_rejects_far_starts_and_batches(roll, roll_starts):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    far = q.copy()
    far[0] += 0.5
    with pytest.warns(DeprecationWarning):
        with pytest.raises(gq.InvalidInputError, match="from the surface"):
            gq.refine_hand(roll, gripper, far)
        with pytest.raises(gq.InvalidInputError, match="refine_hand_batch"):
            gq.refine_hand(roll, gripper, np.stack([q, q]))
        with pytest.raises(gq.InvalidInputError):
            gq.refine_hand(roll, gripper, q[:5])
