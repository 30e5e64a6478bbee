"""SO(3) helpers: exponential and logarithm round trips, the π and 0 edge cases, the hat map."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.geometry.rotation import exp_so3, log_so3, skew


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3))
def test_exp_log_round_trip(vector):
    r = np.array(vector)
    R = exp_so3(r)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    back = log_so3(R)
    assert np.linalg.norm(back) <= np.pi + 1e-12
    assert np.allclose(exp_so3(back), R, atol=1e-12)


def test_log_near_pi_and_zero():
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    for angle in (np.pi, np.pi - 1e-9, np.pi - 1e-5, 1e-10, 0.0):
        R = exp_so3(angle * axis)
        assert np.allclose(exp_so3(log_so3(R)), R, atol=1e-13)


def test_skew_is_cross_product():
    a, b = np.array([0.3, -1.0, 2.0]), np.array([1.5, 0.2, -0.7])
    assert np.allclose(skew(a) @ b, np.cross(a, b))
