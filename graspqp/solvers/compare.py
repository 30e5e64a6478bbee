"""Moved to :mod:`graspqp.bench` (problem files, synthetic problems, references, measurement).

This module re-exports the old names for one release; import them from ``graspqp.bench``.
"""

from __future__ import annotations

from ..bench import (
    BackendRow,
    compare_backends,
    drifting_problems,
    enumerate_solution,
    load_problems,
    measure_backend,
    polish,
    random_problem,
    reference_solution,
    save_problems,
    shifted_geometric_mean,
)

__all__ = [
    "BackendRow",
    "compare_backends",
    "drifting_problems",
    "enumerate_solution",
    "load_problems",
    "measure_backend",
    "polish",
    "random_problem",
    "reference_solution",
    "save_problems",
    "shifted_geometric_mean",
]
