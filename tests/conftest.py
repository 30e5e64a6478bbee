"""Shared test helpers: one finite-difference Jacobian for every derivative check.

Every analytic Jacobian in graspqp (surfaces, residuals, hands, limits) is checked the same
way, as mink's tests do: perturb the argument along each tangent direction with a ``step``
function (plain addition for vectors, a hand's own ``integrate`` on its manifold), difference
the output centrally, and compare column by column.
"""

from __future__ import annotations

from typing import Callable

import os

import numpy as np
import pytest

# The test session (and the commands it spawns) never writes graspqp's offset-table cache into
# the user's cache folder; tests/surfaces/test_table_cache.py turns it on in a temporary one.
os.environ.setdefault("GRASPQP_NO_TABLE_CACHE", "1")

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


# --------------------------------------------------------------------------- the gripper on the towel roll
# Shared by tests/step and tests/refinement: the analytic roll and a few gripper starts on it.

#: The gripper's default fingertip radius and the roll's fingertip-centre radius (metres).
ROLL_RHO = 0.0125
ROLL_RADIUS = 0.05 + ROLL_RHO


@pytest.fixture
def roll():
    """The towel roll as an analytic offset cylinder, 0.05 m x 0.20 m, standing on z = 0."""
    import graspqp as gq

    return gq.Cylinder(0.05, 0.20, ROLL_RHO, center=(0.0, 0.0, 0.10))


@pytest.fixture
def roll_starts():
    """``roll_starts(gripper)``: a few towel-roll starts, every limit met: side/side off the
    equilibrium, top/side, low."""

    def starts(gripper) -> list[np.ndarray]:
        return [
            gripper.from_contacts([ROLL_RADIUS, 0, 0.12],
                                  [ROLL_RADIUS * np.cos(2.5), ROLL_RADIUS * np.sin(2.5), 0.08], approach=[0, -1, 0.3]),
            gripper.from_contacts([0.02, 0.0, 0.2 + ROLL_RHO], [-ROLL_RADIUS, 0.0, 0.12], approach=[0.3, -1, -0.2]),
            gripper.from_contacts([ROLL_RADIUS * np.cos(0.3), ROLL_RADIUS * np.sin(0.3), 0.05],
                                  [-ROLL_RADIUS, 0.0, 0.07], approach=[0.0, 1.0, 0.0]),
        ]

    return starts


@pytest.fixture
def sense():
    """``sense(surface, hand, q, law="approximate", step=0.05)``: what the refinement loop hands
    the stepper at q — the surface query of the fingertips and the law's (k, 3) Δx*."""
    import graspqp as gq
    from graspqp.residuals import residuals_from_surface

    def query_and_law(surface, hand, q, law="approximate", step=0.05):
        point = surface.query(hand.fingertips(q))
        residuals = residuals_from_surface(point, 1, surface.characteristic_length)
        desired = step * surface.characteristic_length * gq.get_law(law).displacement(residuals)[0]
        return point, desired

    return query_and_law
