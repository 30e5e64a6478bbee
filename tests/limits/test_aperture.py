"""The aperture limit: rows that linearize the fingertip distance."""

from __future__ import annotations

import pytest

import numpy as np
from graspqp.errors import InvalidInputError
from graspqp.hands import FreeContacts
from graspqp.limits import ApertureLimit


def test_aperture_limit_rows_linearize_the_aperture():
    hand = FreeContacts(2, aperture_range=(0.02, 0.1))
    q = np.array([0.0, 0.0, 0.0, 0.06, 0.0, 0.0])
    constraint = ApertureLimit().compute(hand, q)
    assert constraint.labels == ("aperture:max", "aperture:min")
    assert np.allclose(constraint.h, [0.04, 0.04])
    assert np.allclose(constraint.G[0], [-1, 0, 0, 1, 0, 0])
    assert constraint.softenable.all()
    # The rows are exact along the line between the fingertips.
    dq = np.array([-0.01, 0, 0, 0.01, 0, 0])
    assert hand.aperture(hand.integrate(q, dq)) == pytest.approx(hand.aperture(q) + constraint.G[0] @ dq)


def test_aperture_limit_needs_a_range():
    with pytest.raises(InvalidInputError, match="aperture range"):
        ApertureLimit().compute(FreeContacts(2), np.arange(6.0))
    with pytest.raises(InvalidInputError):
        ApertureLimit((0.2, 0.1))
