"""graspqp's own check of an LP answer: primal feasibility, optimality, and the margin.

A backend returns x = (λ, t) and multipliers s of the rows t − λᵢ ≤ 0. Whatever status it
reports, the answer is accepted only if every residual below is ≤ :data:`RECHECK_TOL`:

* ``equality``  ‖W λ‖∞ / max(1, max|W|)                       (W λ = 0)
* ``sum``       |1ᵀλ − 1|                                       (1ᵀλ = 1)
* ``bound``     max(0, t − min λ)                               (λ ≥ t)
* ``objective`` max(0, min λ − t)                               (t is as large as λ allows)
* ``dual``      dual feasibility of s, after fixing its sign so that 1ᵀs > 0:
                max(max(0, −min s), |1ᵀs − 1|, ‖s − (z·1 − Wᵀy)‖∞ / max(1, max|W|)),
                with (y, z) the least-squares fit of s = z·1 − Wᵀy
* ``gap``       |z − min λ|: the dual bound z ≥ t* against the primal value min λ ≤ t*

Together they certify t* to within the tolerance, so a solver that says "optimal" on a
wrong (infeasible or sub-optimal) point is caught. The certified margin is min λ.

:func:`accepted` turns the residuals into a yes/no. The feasibility residuals (the first
five) must always pass. The gap must pass relative to max(1, |min λ|) — except where the
verdict is certified anyway: a feasible primal point with min λ > margin tolerance proves
force closure (t* ≥ min λ), and a feasible dual with bound min λ + gap ≤ margin tolerance
proves its absence (t* ≤ z). Nearly rank-deficient grasps (two contacts on one face) have
LPs with weights of order 10³ whose gap no solver closes to 1e-7, although every backend
agrees on the verdict; this keeps them decidable without trusting any solver's flag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["RECHECK_TOL", "RESIDUAL_NAMES", "LPResiduals", "accepted", "recheck_answers"]

RECHECK_TOL = 1e-7
"""Largest accepted residual (W is dimensionless with entries of order 1)."""

RESIDUAL_NAMES = ("equality", "sum", "bound", "objective", "dual", "gap")


@dataclass(frozen=True)
class LPResiduals:
    """Residuals of one accepted (or rejected) LP answer; see the module docstring."""

    equality: float
    sum: float
    bound: float
    objective: float
    dual: float
    gap: float

    @classmethod
    def from_row(cls, row: NDArray[np.float64]) -> "LPResiduals":
        return cls(*(float(value) for value in row))

    @property
    def worst(self) -> float:
        """The largest residual (NaN if any is NaN)."""
        values = np.array([self.equality, self.sum, self.bound, self.objective, self.dual, self.gap])
        return float(np.nan if np.isnan(values).any() else values.max())

    def passed(self, tol: float = RECHECK_TOL) -> bool:
        return bool(self.worst <= tol)


def recheck_answers(
    wrenches: NDArray[np.float64], x: NDArray[np.float64], duals: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Certified margins (n,) and residuals (n, 6) for n answers at once.

    Args:
        wrenches: (n, r, M) the wrench matrices the LPs were built from (rows may be zero
            padding).
        x: (n, M+1) primal points (NaN where a backend gave none).
        duals: (n, M) bound multipliers in the backend's sign convention (NaN if none).
    """
    columns = wrenches.shape[2]
    weights, t = x[:, :columns], x[:, columns]
    scale = np.maximum(1.0, np.abs(wrenches).max(axis=(1, 2)))
    margin = weights.min(axis=1)
    residuals = np.empty((x.shape[0], len(RESIDUAL_NAMES)))
    residuals[:, 0] = np.abs(np.einsum("nrm,nm->nr", wrenches, weights)).max(axis=1) / scale
    residuals[:, 1] = np.abs(weights.sum(axis=1) - 1.0)
    residuals[:, 2] = np.maximum(0.0, t - margin)
    residuals[:, 3] = np.maximum(0.0, margin - t)

    s = duals * np.sign(duals.sum(axis=1))[:, None]
    fit = np.concatenate([-np.swapaxes(wrenches, 1, 2), np.ones((x.shape[0], columns, 1))], axis=2)
    finite = np.isfinite(s).all(axis=1)
    yz = np.full((x.shape[0], fit.shape[2]), np.nan)
    if finite.any():
        yz[finite] = _least_squares_normal(fit[finite], s[finite])
    dual = _dual_residual(fit, yz, s, scale)
    # The normal equations square the condition number; where their fit is not good enough,
    # redo it with the SVD-based pseudo-inverse before rejecting the answer.
    retry = finite & ~(dual <= RECHECK_TOL)
    if retry.any():
        yz[retry] = np.einsum("nkm,nm->nk", np.linalg.pinv(fit[retry]), s[retry])
        dual[retry] = _dual_residual(fit[retry], yz[retry], s[retry], scale[retry])
    residuals[:, 4] = dual
    residuals[:, 5] = np.abs(yz[:, -1] - margin)
    return margin, residuals


def accepted(margin: NDArray[np.float64], residuals: NDArray[np.float64], margin_tol: float) -> NDArray[np.bool_]:
    """(n,) which answers certify their verdict (module docstring); NaN residuals fail."""
    feasible = residuals[:, :5].max(axis=1) <= RECHECK_TOL
    gap = residuals[:, 5]
    exact = gap <= RECHECK_TOL * np.maximum(1.0, np.abs(margin))
    decided = (margin > margin_tol) | (margin + gap <= margin_tol)
    return feasible & (exact | decided)


def _least_squares_normal(fit: NDArray[np.float64], s: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, r+1) least-squares solutions of fit · yz = s through the normal equations."""
    transposed = np.swapaxes(fit, 1, 2)
    gram = transposed @ fit
    rhs = np.einsum("nkm,nm->nk", transposed, s)
    out = np.full(rhs.shape, np.nan)
    try:
        out[:] = np.linalg.solve(gram, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:  # a singular Gram matrix in the stack: go one by one
        for i in range(gram.shape[0]):
            try:
                out[i] = np.linalg.solve(gram[i], rhs[i])
            except np.linalg.LinAlgError:
                pass
    return out


def _dual_residual(
    fit: NDArray[np.float64], yz: NDArray[np.float64], s: NDArray[np.float64], scale: NDArray[np.float64]
) -> NDArray[np.float64]:
    stationarity = np.abs(np.einsum("nmk,nk->nm", fit, yz) - s).max(axis=1) / scale
    return np.maximum.reduce(
        [np.maximum(0.0, -s.min(axis=1)), np.abs(s.sum(axis=1) - 1.0), stationarity]
    )
