"""The old home of the comparison helpers, ``graspqp.solvers.compare``, re-exports graspqp.bench's for one release."""

from __future__ import annotations

import graspqp.bench as bench
from graspqp.solvers import compare


def test_the_old_names_are_graspqp_bench_names():
    assert compare.__all__
    for name in compare.__all__:
        assert getattr(compare, name) is getattr(bench, name), name
