"""The force-closure LP and the rank test, built as plain arrays (solving is elsewhere).

A grasp with primitive wrench matrix W (6 x M) is force closure iff

    rank W = 6   and   t* > 0,   where   t* = max t  s.t.  W λ = 0,  1ᵀλ = 1,  λ ≥ t·1.

(The origin is then a strictly positive combination of columns spanning R⁶, i.e. an
interior point of their convex hull.) The LP is posed over x = (λ₁ … λ_M, t), all free::

    minimise   cᵀx,     c = (0, …, 0, −1)
    subject to A_eq x = b_eq,   A_eq = [[W, 0], [1ᵀ, 0]],   b_eq = (0, …, 0, 1)
               A_ub x ≤ b_ub,   A_ub = [−I, 1],             b_ub = 0        (t − λᵢ ≤ 0)

It is bounded (t ≤ 1/M because Σλ = 1 and λ ≥ t) and, when feasible, attains its
optimum; it is infeasible exactly when 1ᵀ lies in the row space of W (all columns on an
affine hyperplane missing the origin), which :func:`equilibrium_feasible` detects before
any solver runs. Then t* = −∞ (the supremum over the empty set).

Its dual, used to certify optimality (:mod:`graspqp.closure.recheck`), is::

    minimise z  s.t.  s = z·1 − Wᵀy ≥ 0,  1ᵀs = 1     (so t ≤ z for every feasible pair)

where s are the multipliers of the M constraints t − λᵢ ≤ 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError

__all__ = [
    "RANK_RTOL",
    "ClosureLP",
    "build_closure_lp",
    "singular_values",
    "wrench_rank",
    "wrench_ranks",
    "equilibrium_feasible",
    "equilibrium_feasible_given_rank",
    "reduce_rows",
]

RANK_RTOL = 1e-6
"""Singular values of W at or below RANK_RTOL · σ_max count as zero (rank test).

W is dimensionless with entries of order 1. A grasp whose smallest singular value is a
millionth of its largest resists some wrench direction only with forces a million times
its others: numerically not force closure (its ε is below about 1e-6 too). Singular
values come from the eigenvalues of the d x d Gram matrix W Wᵀ (5 µs a grasp instead of
13 for an SVD), which resolves σ_min/σ_max down to about 1e-8, well below this tolerance.
"""


@dataclass(frozen=True)
class ClosureLP:
    """The force-closure LP of one W, as plain arrays (see the module docstring).

    Attributes:
        wrench: (r, M) the (possibly row-reduced) wrench matrix the LP was built from.
        c: (M+1,) cost; minimising cᵀx maximises t = x[-1].
        A_eq, b_eq: (r+1, M+1), (r+1,) equalities W λ = 0 and 1ᵀλ = 1.
        A_ub, b_ub: (M, M+1), (M,) inequalities t − λᵢ ≤ 0.
    """

    wrench: NDArray[np.float64]
    c: NDArray[np.float64]
    A_eq: NDArray[np.float64]
    b_eq: NDArray[np.float64]
    A_ub: NDArray[np.float64]
    b_ub: NDArray[np.float64]

    @property
    def num_wrenches(self) -> int:
        """M, the number of primitive wrenches (λ variables)."""
        return int(self.wrench.shape[1])

    @property
    def num_variables(self) -> int:
        return self.num_wrenches + 1


@lru_cache(maxsize=64)
def _constant_parts(rows: int, columns: int) -> tuple[NDArray[np.float64], ...]:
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


def build_closure_lp(wrench: NDArray[np.float64]) -> ClosureLP:
    """The LP "max t s.t. W λ = 0, 1ᵀλ = 1, λ ≥ t" for an (r, M) wrench matrix W."""
    w = np.asarray(wrench, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] < 1:
        raise InvalidInputError(f"wrench matrix must have shape (r, M), got {w.shape}", "wrench")
    if not np.all(np.isfinite(w)):
        raise InvalidInputError("wrench matrix contains NaN or inf", "wrench")
    return closure_lp_unchecked(w)


def closure_lp_unchecked(w: NDArray[np.float64]) -> ClosureLP:
    """:func:`build_closure_lp` for a finite (r, M) float array already validated (batch loop)."""
    rows, columns = w.shape
    c, b_eq, a_ub, b_ub = _constant_parts(rows, columns)
    a_eq = np.zeros((rows + 1, columns + 1))
    a_eq[:rows, :columns] = w
    a_eq[rows, :columns] = 1.0
    return ClosureLP(wrench=w, c=c, A_eq=a_eq, b_eq=b_eq, A_ub=a_ub, b_ub=b_ub)


def singular_values(matrices: NDArray[np.float64]) -> NDArray[np.float64]:
    """Singular values (descending) of a (d, M) matrix or a (B, d, M) stack, from W Wᵀ."""
    gram = matrices @ np.swapaxes(matrices, -1, -2)
    eigenvalues = np.linalg.eigvalsh(gram)[..., ::-1]
    return np.sqrt(np.maximum(eigenvalues, 0.0))


def wrench_ranks(wrenches: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.int64]:
    """(B,) ranks of a (B, d, M) stack: number of singular values > rtol · σ_max."""
    sigma = singular_values(wrenches)
    return np.count_nonzero(sigma > rtol * sigma[..., :1], axis=-1).astype(np.int64)


def wrench_rank(wrench: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.int64] | int:
    """Rank of W (d, M), or ranks of a stack (B, d, M): singular values > rtol · σ_max."""
    w = np.asarray(wrench, dtype=np.float64)
    ranks = wrench_ranks(w[None] if w.ndim == 2 else w, rtol)
    return int(ranks[0]) if w.ndim == 2 else ranks


def equilibrium_feasible(
    wrench: NDArray[np.float64], rtol: float = RANK_RTOL
) -> NDArray[np.bool_] | bool:
    """Whether W λ = 0, 1ᵀλ = 1 has a solution (for W (r, M) or a stack (B, r, M)).

    It has one iff rank [W; 1ᵀ] = rank W + 1 (1ᵀ is not in the row space of W). Both
    ranks use the relative tolerance ``rtol``.
    """
    w = np.asarray(wrench, dtype=np.float64)
    ones = np.ones(w.shape[:-2] + (1, w.shape[-1]))
    stacked = np.concatenate([w, ones], axis=-2)
    feasible = np.asarray(wrench_rank(stacked, rtol)) > np.asarray(wrench_rank(w, rtol))
    return bool(feasible) if w.ndim == 2 else feasible


def equilibrium_feasible_given_rank(
    wrenches: NDArray[np.float64], ranks: NDArray[np.int64], rtol: float = RANK_RTOL
) -> NDArray[np.bool_]:
    """:func:`equilibrium_feasible` for a (B, d, M) stack whose ranks are known already."""
    ones = np.ones((wrenches.shape[0], 1, wrenches.shape[2]))
    return wrench_ranks(np.concatenate([wrenches, ones], axis=1), rtol) > ranks


def reduce_rows(wrench: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """(r, M) matrix with the null space of W (6, M) and full row rank r = rank W.

    Uᵣᵀ W = Σᵣ Vᵣᵀ from the SVD of W: redundant equality rows would trouble active-set and
    interior-point solvers, and dropping them changes neither the LP's feasible set nor t*.
    """
    u, sigma, vt = np.linalg.svd(wrench, full_matrices=False)
    rank = int(np.count_nonzero(sigma > rtol * sigma[:1]))
    return sigma[:rank, None] * vt[:rank]
