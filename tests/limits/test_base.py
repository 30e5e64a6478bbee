"""Constraint rows: validation and stacking."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.errors import InvalidInputError
from graspqp.limits import Constraint


def test_constraint_validation_and_stack():
    with pytest.raises(InvalidInputError):
        Constraint(np.zeros((2, 3)), np.zeros(3), ("a", "b"))
    first = Constraint(np.eye(2), np.ones(2), ("a:1", "a:2"))
    second = Constraint(-np.eye(2)[:1], np.zeros(1), ("b:1",), [True])
    stacked = Constraint.stack([first, second], 2)
    assert stacked.rows == 3 and stacked.labels == ("a:1", "a:2", "b:1")
    assert stacked.softenable.tolist() == [False, False, True]
    assert np.allclose(stacked.violation(np.array([2.0, -1.0])), [1.0, 0.0, 0.0])
    assert Constraint.stack([], 4).G.shape == (0, 4)


def test_trusted_constraint_and_the_shared_empty_one():
    G, h = np.eye(2), np.array([1.0, 2.0])
    trusted = Constraint.trusted(G, h, ("a:1", "a:2"), np.array([False, True]), {"k": 1})
    checked = Constraint(G, h, ("a:1", "a:2"), [False, True], {"k": 1})
    for name in ("G", "h", "softenable"):
        assert np.array_equal(getattr(trusted, name), getattr(checked, name))
    assert trusted.labels == checked.labels and trusted.info == checked.info and trusted.rows == 2
    empty = Constraint.empty(3)
    assert empty is Constraint.empty(3) and empty.G.shape == (0, 3) and empty.rows == 0
    assert not empty.G.flags.writeable  # shared: nobody may write into it
