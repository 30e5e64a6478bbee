"""Timing a call for the speed benchmarks: the median over samples."""

from __future__ import annotations

import time
from typing import Any, Callable

import numpy as np

__all__ = ["median_time"]


def median_time(function: Callable[[], Any], repeats: int = 200, inner: int = 1) -> float:
    """Median seconds per call of ``function`` over ``repeats`` samples of ``inner`` calls."""
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            function()
        samples.append((time.perf_counter() - start) / inner)
    return float(np.median(samples))
