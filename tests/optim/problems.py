"""Shared QP fixtures of the optim tests: small problems whose optimum is known by hand."""

from __future__ import annotations

import numpy as np

from graspqp.optim import QPProblem


def small_problem() -> QPProblem:
    """min ½‖x‖² + (1, 2, 3)·x  s.t. x1 + x2 + x3 ≤ 0.5 (inactive), x₀ ≥ -0.5, |x| ≤ 1.

    Unconstrained optimum (-1, -2, -3); with the box and the lower bound on x₀ the
    optimum is (-0.5, -1, -1).
    """
    return QPProblem(
        P=np.eye(3), q=[1.0, 2.0, 3.0], G=np.array([[1.0, 1.0, 1.0], [-1.0, 0.0, 0.0]]), h=[0.5, 0.5],
        lb=-np.ones(3), ub=np.ones(3), row_labels=("sum:max", "x0:min"),
    )


def conflicting_problem() -> QPProblem:
    """x₀ ≤ -1 and x₀ ≥ 1 cannot both hold; x₁ ≤ 0.2 can."""
    return QPProblem(
        np.eye(2), [0.0, -1.0], G=np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]), h=[-1.0, -1.0, 0.2],
        lb=[-5.0, -5.0], ub=[5.0, 5.0], row_labels=("limit:upper", "limit:lower", "other:x1"),
    )
