"""The two accuracy levels: the solvers' own tolerances, or graspqp's."""

from __future__ import annotations

import pytest

from graspqp.bench import backend_settings, default_tolerances, make_bench_backend
from graspqp.errors import UnknownNameError
from graspqp.solvers import available_solvers


def make_bench_backend_settings(name: str, accuracy: str) -> dict:
    return make_bench_backend(name, accuracy).settings


def test_accuracy_levels_use_the_solvers_own_or_graspqps_tolerances():
    assert make_bench_backend_settings("osqp", "high_accuracy")["eps_abs"] == 1e-9
    default = make_bench_backend_settings("osqp", "default")
    assert "eps_abs" not in default and default["verbose"] is False
    assert make_bench_backend_settings("daqp", "default") == {}
    assert make_bench_backend("qpsolvers:piqp", "default").options == {}
    assert make_bench_backend("qpsolvers:piqp", "high_accuracy").options["eps_duality_gap_abs"] == 1e-18
    with pytest.raises(UnknownNameError):
        backend_settings("daqp", "medium")
    for name in available_solvers():
        assert default_tolerances(name) != "?", name


def test_a_backend_without_default_level_settings_is_named_in_the_error():
    with pytest.raises(UnknownNameError, match="no-such-backend"):
        backend_settings("no-such-backend", "default")
    assert backend_settings("no-such-backend", "high_accuracy") == {}
