"""Soft rows: turn chosen inequality rows of a QP into penalised rows with their own slack.

:func:`soften` makes conflicting limits give a feasible problem; its :class:`SlackMap`
reads a solution of the softened problem back in the original's terms and reports which
soft rows were violated and by how much.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError
from .qp import QPProblem
from .solution import QPSolution
from .tolerance import DEFAULT_TOLERANCE

Array = NDArray[np.float64]

__all__ = ["SlackMap", "SoftRowViolation", "soften"]

_isfinite = math.isfinite


@dataclass(frozen=True)
class SoftRowViolation:
    """A soft row that the solution violates: G_row x − h_row = ``amount`` > 0."""

    label: str
    row: int
    amount: float


@dataclass(frozen=True, eq=False)
class SlackMap:
    """How :func:`soften` extended a problem, to read a solution back in its terms.

    The softened problem's variables are z = (x, s): the first ``n`` entries are the
    original x, then one slack s_k ≥ 0 per soft row, s_k belonging to row ``rows[k]`` of G.

    Attributes:
        n: number of original variables.
        rows: the softened row indices of G, in slack order.
        labels: their labels.
        penalty: quadratic weight (cost ½·penalty·‖s‖²).
        linear_penalty: linear weight (cost linear_penalty·Σ s).
        original: the problem before softening.
    """

    n: int
    rows: tuple[int, ...]
    labels: tuple[str, ...]
    penalty: float
    linear_penalty: float
    original: QPProblem

    def x(self, z: "ArrayLike | QPSolution") -> Array:
        """The original variables of a softened solution (z or a QPSolution)."""
        return self._z(z)[: self.n].copy()

    def slacks(self, z: "ArrayLike | QPSolution") -> Array:
        """The slack of each soft row (same order as ``rows``)."""
        return self._z(z)[self.n :].copy()

    def violations(self, z: "ArrayLike | QPSolution", tol: float | None = None) -> list[SoftRowViolation]:
        """Soft rows whose original inequality x violates by more than ``tol·s``.

        The amount is G_i x − h_i measured on the original row (not read from the slack),
        so it is right even if a solver left a slack larger than needed. ``tol`` defaults
        to :attr:`Tolerance.primal`; s is the original problem's :attr:`QPProblem.rhs_scale`.
        """
        tol = DEFAULT_TOLERANCE.primal if tol is None else tol
        x = self.x(z)
        rows = list(self.rows)
        amounts = self.original.G[rows] @ x - self.original.h[rows]
        limit = tol * self.original.rhs_scale
        return [
            SoftRowViolation(label, row, float(amount))
            for row, label, amount in zip(self.rows, self.labels, amounts)
            if amount > limit
        ]

    def _z(self, z: "ArrayLike | QPSolution") -> Array:
        array = np.asarray(z.x if isinstance(z, QPSolution) else z, dtype=np.float64)
        if array.shape != (self.n + len(self.rows),):
            raise InvalidInputError(
                f"expected a softened solution of length {self.n + len(self.rows)}, got shape {array.shape}", "z"
            )
        return array


def _select_rows(problem: QPProblem, rows: "Iterable[int | str] | str") -> tuple[int, ...]:
    m = problem.n_ineq
    labels = problem.labels
    chosen: list[int] = []
    for item in [rows] if isinstance(rows, str) else rows:
        if isinstance(item, str):
            if item == "all":
                matches = list(range(m))
            else:
                # An exact label, or a group prefix: "collision" matches "collision:palm/object".
                matches = [i for i, label in enumerate(labels) if label == item or label.startswith(item + ":")]
            if not matches:
                raise InvalidInputError(f"no row of G is labelled {item!r} (labels: {', '.join(labels)})", "rows")
            chosen += matches
        else:
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, (int, np.integer)):
                raise InvalidInputError(f"rows must be row indices or labels, got {item!r}", "rows")
            index = int(item)
            if not -m <= index < m:
                raise InvalidInputError(f"row index {index} is out of range for G with {m} rows", "rows")
            chosen.append(index % m)
    if not chosen:
        raise InvalidInputError("no rows chosen to soften", "rows")
    return tuple(dict.fromkeys(chosen))  # keep the order, drop repeats


def soften(
    problem: QPProblem,
    rows: "Sequence[int | str] | str",
    penalty: float = 1e6,
    linear_penalty: float = 0.0,
) -> tuple[QPProblem, SlackMap]:
    """Make chosen rows of G soft: each gets its own slack s_i ≥ 0 and

        minimise   ½ xᵀPx + qᵀx + ½·penalty·‖s‖² + linear_penalty·Σ s
        subject to G_i x − s_i ≤ h_i   (the soft rows; the other rows, A x = b and the
                                        bounds stay as they were)

    Then any x meeting the hard rows and bounds is feasible, so conflicting soft limits no
    longer make the problem infeasible. With a quadratic penalty alone a soft row is
    violated by (its multiplier)/penalty even when it could be met; a ``linear_penalty``
    larger than the row's multiplier makes the penalty exact (no violation whenever the
    soft rows can all be met), so use both for limits that must hold whenever they can.

    Args:
        problem: the problem to soften.
        rows: row indices, row labels, label groups (``"collision"`` matches every
            ``"collision:..."`` row), or ``"all"``.
        penalty: the quadratic weight, > 0.
        linear_penalty: the linear weight, ≥ 0.

    Returns:
        (the softened problem over z = (x, s), the :class:`SlackMap` that reads it back).

    Raises:
        InvalidInputError: ``problem`` not a QPProblem or without inequality rows, unknown
            rows, a penalty out of range.
    """
    if not isinstance(problem, QPProblem):
        raise InvalidInputError(f"problem must be a QPProblem, got {type(problem).__name__}", "problem")
    if problem.G is None or problem.n_ineq == 0:
        raise InvalidInputError("the problem has no inequality rows to soften", "problem")
    for name, value, allow_zero in (("penalty", penalty, False), ("linear_penalty", linear_penalty, True)):
        if not (isinstance(value, (int, float)) and _isfinite(value) and (value > 0 or (allow_zero and value == 0))):
            raise InvalidInputError(f"{name} must be a finite number {'>= 0' if allow_zero else '> 0'}, got {value!r}",
                                    name)
    chosen = _select_rows(problem, rows)
    n, k = problem.n, len(chosen)
    P = np.zeros((n + k, n + k))
    P[:n, :n] = problem.P
    P[n:, n:] = penalty * np.eye(k)
    q = np.concatenate([problem.q, np.full(k, float(linear_penalty))])
    G = np.hstack([problem.G, np.zeros((problem.n_ineq, k))])
    G[list(chosen), n + np.arange(k)] = -1.0
    A = None if problem.A is None else np.hstack([problem.A, np.zeros((problem.n_eq, k))])
    lb = np.concatenate([problem.lb if problem.lb is not None else np.full(n, -np.inf), np.zeros(k)])
    ub = np.concatenate([problem.ub if problem.ub is not None else np.full(n, np.inf), np.full(k, np.inf)])
    softened = QPProblem(P, q, G, problem.h, A, problem.b, lb, ub, problem.labels)
    mapping = SlackMap(n, chosen, tuple(problem.labels[i] for i in chosen), float(penalty), float(linear_penalty),
                       problem)
    return softened, mapping
