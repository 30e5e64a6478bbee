"""Shared fixtures of the solver tests (as qpsolvers' tests/problems.py): problems and fake backends."""

from __future__ import annotations

import numpy as np

from graspqp.optim import QPProblem
from graspqp.solvers import Backend, BackendAnswer, make_backend
from graspqp.bench import random_problem


def infeasible_problem() -> QPProblem:
    """Aperture-like conflict: x₀ ≥ 0.03 (object width) but x₀ ≤ 0.02 (max opening)."""
    return QPProblem(
        np.eye(3), [0.01, 0.0, 0.0], G=np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]]), h=[-0.03, 0.02, 0.05],
        lb=-0.1 * np.ones(3), ub=0.1 * np.ones(3), row_labels=("aperture:min", "aperture:max", "collision:palm"),
    )


def feasible_problem() -> QPProblem:
    return random_problem(np.random.default_rng(11), 7, 16, box=0.05)


class WrongPointBackend(Backend):
    """Claims success with a point that is off by 1e-3 (and the right shape)."""

    name = "fake:wrong"

    def __init__(self) -> None:
        self.calls = 0

    def solve(self, problem: QPProblem) -> BackendAnswer:
        self.calls += 1
        exact = make_backend("daqp").solve(problem)
        return BackendAnswer(x=exact.x + 1e-3, status="solved", duals=exact.duals)


class RaisingBackend(Backend):
    name = "fake:raises"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        raise ValueError("matrix is singular")


class NoPointBackend(Backend):
    name = "fake:none"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        return BackendAnswer(x=None, status="solved")
