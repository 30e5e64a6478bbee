"""Tolerance bundles of the re-checks: validated, and one number for all fields."""

from __future__ import annotations

import pytest

from graspqp.errors import InvalidInputError
from graspqp.optim import DEFAULT_LP_TOLERANCE, MARGIN_TOL, RECHECK_TOL, LPTolerance, Tolerance


def test_tolerance_rejects_nonpositive_values():
    with pytest.raises(InvalidInputError):
        Tolerance(primal=0.0)
    with pytest.raises(InvalidInputError):
        Tolerance.of("tight")
    assert Tolerance.of(1e-5) == Tolerance(1e-5, 1e-5, 1e-5)


def test_lp_tolerance_defaults_are_the_documented_values():
    assert DEFAULT_LP_TOLERANCE == LPTolerance(residual=RECHECK_TOL, margin=MARGIN_TOL)
    assert RECHECK_TOL == 1e-7 and MARGIN_TOL == 1e-7
    assert LPTolerance.of(None) is DEFAULT_LP_TOLERANCE
    assert LPTolerance.of(1e-9) == LPTolerance(residual=1e-9)
    with pytest.raises(InvalidInputError):
        LPTolerance(residual=-1.0)
    with pytest.raises(InvalidInputError):
        LPTolerance.of("loose")
