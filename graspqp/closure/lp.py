"""The rank test and the force-closure LP of a wrench matrix (solving is :mod:`graspqp.solvers`).

A grasp with primitive wrench matrix W (6 x M) is force closure iff

    rank W = 6   and   t* > 0,   where   t* = max t  s.t.  W λ = 0,  1ᵀλ = 1,  λ ≥ t·1.

(The origin is then a strictly positive combination of columns spanning R⁶, i.e. an
interior point of their convex hull.) The LP as plain arrays, its dual and its re-check
are :class:`graspqp.optim.lp.LPProblem` and :mod:`graspqp.optim.kkt`; this module decides
which W it is posed for. The LP is infeasible exactly when 1ᵀ lies in the row space of W
(all columns on an affine hyperplane missing the origin), which :func:`equilibrium_feasible`
detects before any solver runs. Then t* = −∞ (the supremum over the empty set).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._validate import as_float_array, as_number, check_finite
from ..errors import InvalidInputError
from ..optim.lp import LPProblem

__all__ = [
    "RANK_RTOL",
    "ClosureLP",
    "LPProblem",
    "build_closure_lp",
    "closure_lp_unchecked",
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


ClosureLP = LPProblem
"""The LP's former name here; it is :class:`graspqp.optim.lp.LPProblem`."""


def build_closure_lp(wrench: NDArray[np.float64]) -> LPProblem:
    """The LP "max t s.t. W λ = 0, 1ᵀλ = 1, λ ≥ t" for an (r, M) wrench matrix W."""
    w = as_float_array(wrench, "wrench")
    if w.ndim != 2 or w.shape[1] < 1:
        raise InvalidInputError(f"wrench matrix must have shape (r, M), got {w.shape}", "wrench")
    check_finite(w, "wrench")
    return LPProblem.from_wrench(w)


def closure_lp_unchecked(w: NDArray[np.float64], dimension: int | None = None) -> LPProblem:
    """:func:`build_closure_lp` for a finite (r, M) float array already validated (batch loop).

    ``dimension``: the rows d ≥ r of the grasp's wrench space when W was row-reduced.
    """
    return LPProblem.from_wrench(w, dimension)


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
    """Rank of W (d, M), or ranks of a stack (B, d, M): singular values > rtol · σ_max.

    Raises:
        InvalidInputError: W not a finite real (d, M) or (B, d, M) array, rtol not within [0, 1].
    """
    w = as_float_array(wrench, "wrench")
    if w.ndim not in (2, 3) or w.shape[-1] < 1:
        raise InvalidInputError(f"wrench must have shape (d, M) or (B, d, M), got {w.shape}", "wrench")
    check_finite(w, "wrench")
    rtol = as_number(rtol, "rtol", low=0.0, high=1.0)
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
    batch = (lambda m: m[None]) if w.ndim == 2 else (lambda m: m)
    feasible = wrench_ranks(batch(stacked), rtol) > wrench_ranks(batch(w), rtol)
    return bool(feasible[0]) if w.ndim == 2 else feasible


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
