"""The force-closure LP as plain arrays (graspqp.optim.lp), built by the closure package."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.closure import build_closure_lp
from graspqp.errors import InvalidInputError
from graspqp.optim import LPProblem


def test_lp_arrays_are_the_documented_ones():
    w = np.arange(12.0).reshape(2, 6)
    lp = build_closure_lp(w)
    assert lp.num_wrenches == 6 and lp.num_variables == 7
    np.testing.assert_array_equal(lp.c, [0, 0, 0, 0, 0, 0, -1])
    np.testing.assert_array_equal(lp.A_eq[:2, :6], w)
    np.testing.assert_array_equal(lp.A_eq[:2, 6], 0)
    np.testing.assert_array_equal(lp.A_eq[2], [1, 1, 1, 1, 1, 1, 0])
    np.testing.assert_array_equal(lp.b_eq, [0, 0, 1])
    np.testing.assert_array_equal(lp.A_ub, np.hstack([-np.eye(6), np.ones((6, 1))]))
    np.testing.assert_array_equal(lp.b_ub, 0)
    with pytest.raises(InvalidInputError, match="NaN"):
        build_closure_lp(np.full((6, 3), np.nan))


def test_lp_remembers_the_rows_of_its_wrench_space():
    reduced = build_closure_lp(np.ones((5, 12)))
    assert reduced.dimension == 5 and reduced.num_wrenches == 12
    padded = LPProblem.from_wrench(np.ones((5, 12)), dimension=6)
    assert padded.dimension == 6 and padded.A_eq.shape == (6, 13)
