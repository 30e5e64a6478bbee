"""Shared fixtures of the benchmarking tests: the recorded problem sets, loaded once."""

from __future__ import annotations

import pytest

from graspqp.bench import ProblemSet, load_problem_sets


@pytest.fixture(scope="session")
def recorded() -> dict[str, ProblemSet]:
    """The problem sets in benchmarks/data (experiment1, towel_roll, bottles)."""
    return load_problem_sets()
