"""The force-closure linear program as plain arrays (built by :mod:`graspqp.closure.lp`).

For a wrench matrix W (r x M) the LP is

    t* = max t  s.t.  W λ = 0,  1ᵀλ = 1,  λ ≥ t·1,

posed over x = (λ₁ … λ_M, t), all free::

    minimise   cᵀx,     c = (0, …, 0, −1)
    subject to A_eq x = b_eq,   A_eq = [[W, 0], [1ᵀ, 0]],   b_eq = (0, …, 0, 1)
               A_ub x ≤ b_ub,   A_ub = [−I, 1],             b_ub = 0        (t − λᵢ ≤ 0)

It is bounded (t ≤ 1/M because Σλ = 1 and λ ≥ t) and, when feasible, attains its
optimum; it is infeasible exactly when 1ᵀ lies in the row space of W (all columns on an
affine hyperplane missing the origin). Its dual, used to certify optimality
(:mod:`graspqp.optim.kkt`), is::

    minimise z  s.t.  s = z·1 − Wᵀy ≥ 0,  1ᵀs = 1     (so t ≤ z for every feasible pair)

where s are the multipliers of the M constraints t − λᵢ ≤ 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar, Sequence

import numpy as np
from numpy.typing import NDArray

from .kkt import check_lp_batch_unchecked
from .solution import LPCheck
from .tolerance import DEFAULT_LP_TOLERANCE, LPTolerance

Array = NDArray[np.float64]

__all__ = ["LPProblem"]


@dataclass(frozen=True)
class LPProblem:
    """The force-closure LP of one W, as plain arrays (see the module docstring).

    Attributes:
        wrench: (r, M) the (possibly row-reduced) wrench matrix the LP was built from.
        c: (M+1,) cost; minimising cᵀx maximises t = x[-1].
        A_eq, b_eq: (r+1, M+1), (r+1,) equalities W λ = 0 and 1ᵀλ = 1.
        A_ub, b_ub: (M, M+1), (M,) inequalities t − λᵢ ≤ 0.
        dimension: d ≥ r, the rows of the grasp's wrench space before row reduction (6);
            the re-check pads W back to d rows with zeros, as the batch verdicts do.
    """

    wrench: Array
    c: Array
    A_eq: Array
    b_eq: Array
    A_ub: Array
    b_ub: Array
    dimension: int

    #: The problem kind the solver registry files this problem's backends under.
    kind: ClassVar[str] = "lp"

    @classmethod
    def from_wrench(cls, wrench: Array, dimension: int | None = None) -> "LPProblem":
        """The LP of a finite (r, M) float array (not validated: :func:`graspqp.closure.lp.build_closure_lp` does)."""
        rows, columns = wrench.shape
        c, b_eq, a_ub, b_ub = _constant_parts(rows, columns)
        a_eq = np.zeros((rows + 1, columns + 1))
        a_eq[:rows, :columns] = wrench
        a_eq[rows, :columns] = 1.0
        return cls(wrench, c, a_eq, b_eq, a_ub, b_ub, rows if dimension is None else dimension)

    @property
    def num_wrenches(self) -> int:
        """M, the number of primitive wrenches (λ variables)."""
        return int(self.wrench.shape[1])

    @property
    def num_variables(self) -> int:
        return self.num_wrenches + 1

    def check(
        self, x: Array | None, duals: Array | None = None, tolerance: LPTolerance | None = None
    ) -> LPCheck:
        """Re-check one answer: x = (λ, t) and the multipliers of t − λᵢ ≤ 0 (:mod:`graspqp.optim.kkt`)."""
        return check_lp_batch_unchecked([self], [x], [duals], tolerance or DEFAULT_LP_TOLERANCE)[0]

    @classmethod
    def check_many(
        cls,
        problems: Sequence["LPProblem"],
        points: Sequence[Array | None],
        duals: Sequence[Array | None],
        tolerance: LPTolerance | None = None,
    ) -> list[LPCheck]:
        """The checks of many answers in one vectorised pass (:func:`graspqp.optim.checked.check_lp_batch`)."""
        return check_lp_batch_unchecked(problems, points, duals, tolerance or DEFAULT_LP_TOLERANCE)

    def __repr__(self) -> str:
        return f"LPProblem(rows={self.wrench.shape[0]}, wrenches={self.num_wrenches}, dimension={self.dimension})"


@lru_cache(maxsize=64)
def _constant_parts(rows: int, columns: int) -> tuple[Array, ...]:
    """c, b_eq, A_ub, b_ub: they depend only on the sizes, so build them once (read-only)."""
    c = np.zeros(columns + 1)
    c[-1] = -1.0
    b_eq = np.zeros(rows + 1)
    b_eq[-1] = 1.0
    a_ub = np.hstack([-np.eye(columns), np.ones((columns, 1))])
    b_ub = np.zeros(columns)
    for array in (c, b_eq, a_ub, b_ub):
        array.setflags(write=False)
    return c, b_eq, a_ub, b_ub
