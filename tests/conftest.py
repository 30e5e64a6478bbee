"""Shared test helpers: one finite-difference Jacobian for every derivative check.

Every analytic Jacobian in graspqp (surfaces, residuals, hands, limits) is checked the same
way, as mink's tests do: perturb the argument along each tangent direction with a ``step``
function (plain addition for vectors, a hand's own ``integrate`` on its manifold), difference
the output centrally, and compare column by column.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import pytest

FD_EPS = 1e-6


def finite_difference_jacobian(
    function: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    *,
    dimension: int | None = None,
    step: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    eps: float = FD_EPS,
) -> np.ndarray:
    """Central differences ``J[:, j] = (F(x ⊕ ε e_j) − F(x ⊕ −ε e_j)) / 2ε``.

    Args:
        function: x ↦ F(x), any array; it is flattened.
        x: the point.
        dimension: the tangent dimension (default ``x.size``).
        step: ``step(x, δ)`` = x ⊕ δ (default x + δ); pass ``hand.integrate`` for a hand.
        eps: the difference step ε.

    Returns:
        (F.size, dimension) Jacobian.
    """
    x = np.asarray(x, dtype=float)
    n = x.size if dimension is None else dimension
    move = step if step is not None else (lambda base, delta: base + delta.reshape(base.shape))
    columns = []
    for e in np.eye(n):
        plus = np.asarray(function(move(x, eps * e)), dtype=float)
        minus = np.asarray(function(move(x, -eps * e)), dtype=float)
        columns.append((plus - minus).ravel() / (2.0 * eps))
    return np.column_stack(columns)


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator: every random test is reproducible."""
    return np.random.default_rng(0)
