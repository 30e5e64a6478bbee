"""graspqp's own re-check of a solver's answer: feasibility and optimality, for the QP and the LP.

No answer is used because a solver says "solved"; it is used because it passes this test.

**QP** (:func:`check_qp_unchecked`, called by :meth:`QPProblem.check`: the KKT conditions of a
convex QP, with tolerances). On the stacked rows ``lo ≤ C x ≤ up``
(:class:`~graspqp.optim.qp.StackedRows`) let ``s = max(1, largest finite |entry| of h, b,
lb, ub)``. The point passes when it is feasible, ``max violation ≤ tol.primal · s``, and
multipliers y exist with

    ‖P x + q + Cᵀ y‖∞ ≤ tol.optimality · max(‖P x‖∞, ‖q‖∞) + ‖P‖max · tol.primal · s,

where each yᵢ pushes on a side (upper if yᵢ > 0, lower if yᵢ < 0) whose slack σᵢ is small
enough for complementarity: ``|yᵢ| · σᵢ ≤ tol.optimality · (|xᵀPx| + |qᵀx|) + ‖P‖max ·
(tol.primal · s)²`` — a bound on the objective that row could still gain, so the test
certifies the objective to about ``tol.optimality`` relative; an absent side has infinite
slack, so a wrong-sign multiplier never survives. The last term of the first inequality
allows for a point within the primal tolerance of the optimum. The multipliers are the
solver's own, with every multiplier failing the complementarity bound set to 0; if that
leaves the residual too large, or the solver gave none, the best multipliers on the sides
with slack ≤ ``tol.active · s`` are computed by non-negative least squares (equality
multipliers split into two non-negative halves) and tried instead. The test does not check
that P is positive semidefinite (that would cost an eigen-decomposition per step);
:meth:`QPProblem.is_convex` does, on request.

**LP** (:func:`lp_residuals`, :func:`lp_accepted`, :func:`check_lp_batch`). The
force-closure LP (:mod:`graspqp.optim.lp`) answer is x = (λ, t) with multipliers s of the
rows t − λᵢ ≤ 0. Whatever status the solver reports, the answer is accepted only if every
residual below is ≤ :data:`~graspqp.optim.tolerance.RECHECK_TOL`:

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

:func:`lp_accepted` turns the residuals into a yes/no. The feasibility residuals (the first
five) must always pass. The gap must pass relative to max(1, |min λ|) — except where the
verdict is certified anyway: a feasible primal point with min λ > margin tolerance proves
force closure (t* ≥ min λ), and a feasible dual with bound min λ + gap ≤ margin tolerance
proves its absence (t* ≤ z). Nearly rank-deficient grasps (two contacts on one face) have
LPs with weights of order 10³ whose gap no solver closes to 1e-7, although every backend
agrees on the verdict; this keeps them decidable without trusting any solver's flag.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .solution import RESIDUAL_NAMES, LPCheck, QPCheck, QPDuals
from .tolerance import DEFAULT_LP_TOLERANCE, RECHECK_TOL, LPTolerance, Tolerance

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .lp import LPProblem
    from .qp import QPProblem

Array = NDArray[np.float64]

__all__ = ["check_lp_batch_unchecked", "check_qp_unchecked", "lp_accepted_unchecked", "lp_residuals_unchecked"]

_add_reduce = np.add.reduce
_HUGE = 1e300  # stands for an infinite slack where 0 · inf would be NaN
_isfinite = math.isfinite


# --------------------------------------------------------------------------- the QP


def check_qp_unchecked(problem: "QPProblem", x: ArrayLike | None, duals: QPDuals | None, tol: Tolerance) -> QPCheck:
    """Re-check a candidate QP solution x (the test in the module docstring); :func:`check_qp` without its type checks.

    None, a wrong shape or non-finite entries give a failed check, not an exception.
    """
    if x is None:
        return QPCheck.failure(problem, "the backend returned no point", tol)
    x = np.asarray(x, dtype=np.float64)
    n = problem.P.shape[0]
    if x.shape != (n,):
        return QPCheck.failure(problem, f"the point has shape {x.shape}, expected ({n},)", tol)
    if not _isfinite(float(_add_reduce(x))):
        return QPCheck.failure(problem, "the point contains NaN or inf", tol)
    st = problem.stacked
    v = st.M @ x  # (P x, qᵀx, C x) in one product
    Px, r = v[:n], v[n + 1 :]
    slack_up = st.up - r
    slack_lo = r - st.lo
    if r.size:
        worst_up, worst_lo = float(slack_up.min()), float(slack_lo.min())  # NaN if x is not finite
        violation = max(0.0, -min(worst_up, worst_lo)) if worst_up == worst_up and worst_lo == worst_lo else math.nan
    else:
        violation = 0.0
    if not _isfinite(violation):  # overflow: x is finite but astronomically far out
        return QPCheck.failure(problem, "the point is infinitely far outside the constraints", tol)
    scale = problem._scales[0]
    xPx, qx = float(x @ Px), float(v[n])
    ok, stationarity, y, method = _stationarity(problem, Px, xPx, qx, slack_up, slack_lo, duals, tol)
    primal_ok = violation <= tol.primal * scale  # False for NaN
    reason = ""
    if not primal_ok or not ok:
        reason = _reason(problem, primal_ok, ok, violation, stationarity, slack_up, slack_lo, tol)
    return QPCheck(
        problem=problem, x=x, Px=Px, qx=qx, xPx=xPx, slack_up=slack_up, slack_lo=slack_lo,
        passed=not reason, reason=reason, primal_residual=violation, stationarity=stationarity,
        optimality_method=method, multipliers=None if y is None else QPDuals(y, st.n_box, st.n_ineq, st.n_eq),
        tolerance=tol,
    )


def _stationarity(
    problem: "QPProblem", Px: Array, xPx: float, qx: float, slack_up: Array, slack_lo: Array,
    duals: QPDuals | None, tol: Tolerance,
) -> tuple[bool, float, Array | None, str]:
    """(passes, relative residual, multipliers, method) of the KKT stationarity test."""
    st = problem.stacked
    gradient = Px + problem.q
    scale, p_max, q_max = problem._scales
    stationary_scale = max(float(np.abs(Px).max()), q_max)
    allowed_residual = tol.optimality * stationary_scale + p_max * tol.primal * scale
    # Complementarity allowance per row, in objective units (|y_i|·slack_i ≤ it): the
    # optimality tolerance times the size of the objective's terms |xᵀPx| + |qᵀx|.
    allowed_gap = tol.optimality * (abs(xPx) + abs(qx)) + p_max * (tol.primal * scale) ** 2
    rows = slack_up.size
    ok = False
    stationarity = math.inf
    y = None
    method = "active-set"
    if duals is not None and duals.y.shape == slack_up.shape:
        raw = duals.y
        pushes_up = raw > 0
        # The slack of the side each multiplier pushes on (huge, not inf, for an absent
        # side, so that 0 · slack stays 0); keep the multiplier only where
        # |y|·slack is within the allowance: KKT signs and complementarity in one test.
        side_slack = np.minimum(np.where(pushes_up, slack_up, slack_lo), _HUGE)
        y = raw * (np.abs(raw) * side_slack <= allowed_gap)
        residual = float(np.abs(gradient + y @ st.C).max()) if rows else float(np.abs(gradient).max())
        ok = residual <= allowed_residual
        stationarity = _relative(residual, stationary_scale)
        method = "duals"
    if not ok:
        threshold = tol.active * scale
        y_nnls = _best_multipliers(st.C, gradient, slack_up <= threshold, slack_lo <= threshold)
        residual = float(np.abs(gradient + y_nnls @ st.C).max()) if rows else float(np.abs(gradient).max())
        relative = _relative(residual, stationary_scale)
        if y is None or relative < stationarity:
            ok = residual <= allowed_residual
            stationarity, y = relative, y_nnls
            method = "active-set" if duals is None else "active-set (solver duals failed)"
    return ok, stationarity, y, method


def _reason(
    problem: "QPProblem", primal_ok: bool, ok: bool, violation: float, stationarity: float, slack_up: Array,
    slack_lo: Array, tol: Tolerance,
) -> str:
    reasons = []
    if not primal_ok:
        reasons.append(
            f"infeasible: the worst constraint ({_worst_row(problem, slack_up, slack_lo)}) is violated by "
            f"{violation:.3g}, allowed {tol.primal * problem.rhs_scale:.3g}"
        )
    if not ok:
        reasons.append(
            f"not optimal: KKT stationarity residual {stationarity:.3g} (relative) exceeds {tol.optimality:.3g}"
        )
    return "; ".join(reasons)


def _relative(residual: float, scale: float) -> float:
    if scale > 0:
        return residual / scale
    return 0.0 if residual == 0 else math.inf


def _best_multipliers(C: Array, gradient: Array, at_up: NDArray[np.bool_], at_lo: NDArray[np.bool_]) -> Array:
    """Non-negative least squares on the active sides: min ‖g + Cᵀy‖ with y signed by side."""
    y = np.zeros(C.shape[0])
    up_rows = np.flatnonzero(at_up)
    lo_rows = np.flatnonzero(at_lo)
    if not up_rows.size and not lo_rows.size:
        return y
    from scipy.optimize import nnls  # lazy: only reached when the solver's multipliers fail

    basis = np.concatenate([C[up_rows], -C[lo_rows]]).T
    try:
        weights, _ = nnls(basis, -gradient, maxiter=50 * basis.shape[1] + 50)
    except RuntimeError:  # iteration limit: the zero multipliers (the check then fails)
        return y
    np.add.at(y, up_rows, weights[: up_rows.size])
    np.add.at(y, lo_rows, -weights[up_rows.size :])
    return y


def _worst_row(problem: "QPProblem", slack_up: Array, slack_lo: Array) -> str:
    if not slack_up.size:
        return "none"
    with np.errstate(invalid="ignore"):
        worst = np.fmin(slack_up, slack_lo)
    if np.isnan(worst).all():
        return "x is not finite"
    i = int(np.nanargmin(worst))
    side = "upper" if slack_up[i] <= slack_lo[i] else "lower"
    return f"{problem.stacked_labels[i]}, {side} side"


# --------------------------------------------------------------------------- the force-closure LP


def lp_residuals_unchecked(
    wrenches: Array, x: Array, duals: Array, tol: float = RECHECK_TOL
) -> tuple[Array, Array]:
    """Certified margins (n,) and residuals (n, 6) for n LP answers at once.

    Args:
        wrenches: (n, r, M) the wrench matrices the LPs were built from (rows may be zero
            padding).
        x: (n, M+1) primal points (NaN where a backend gave none).
        duals: (n, M) bound multipliers in the backend's sign convention (NaN if none).
        tol: the residual tolerance; a least-squares dual fit worse than it is redone
            with the SVD before the answer is judged.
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
    retry = finite & ~(dual <= tol)
    if retry.any():
        yz[retry] = np.einsum("nkm,nm->nk", np.linalg.pinv(fit[retry]), s[retry])
        dual[retry] = _dual_residual(fit[retry], yz[retry], s[retry], scale[retry])
    residuals[:, 4] = dual
    residuals[:, 5] = np.abs(yz[:, -1] - margin)
    return margin, residuals


def lp_accepted_unchecked(margin: Array, residuals: Array, tolerance: LPTolerance = DEFAULT_LP_TOLERANCE) -> NDArray[np.bool_]:
    """(n,) which answers certify their verdict (module docstring); NaN residuals fail."""
    feasible = residuals[:, :5].max(axis=1) <= tolerance.residual
    gap = residuals[:, 5]
    exact = gap <= tolerance.residual * np.maximum(1.0, np.abs(margin))
    decided = (margin > tolerance.margin) | (margin + gap <= tolerance.margin)
    return feasible & (exact | decided)


def check_lp_batch_unchecked(
    problems: Sequence["LPProblem"],
    points: Sequence[Array | None],
    duals: Sequence[Array | None],
    tolerance: LPTolerance = DEFAULT_LP_TOLERANCE,
) -> list[LPCheck]:
    """:class:`LPCheck` of each (LP, point, bound multipliers), re-checked together.

    LPs of one size (rows d of the grasp's wrench space, M wrenches) are checked in one
    vectorised pass, each W padded back to d rows with zeros as its batch verdicts are; a
    point or multipliers of the wrong shape count as missing (NaN residuals: rejected).
    """
    checks: list[LPCheck | None] = [None] * len(problems)
    groups: dict[tuple[int, int], list[int]] = {}
    for index, problem in enumerate(problems):
        groups.setdefault((problem.dimension, problem.num_wrenches), []).append(index)
    for (rows, columns), members in groups.items():
        wrenches = _stack([problems[i].wrench for i in members], (rows, columns), 0.0, pad=True)
        x = _stack([points[i] for i in members], (columns + 1,), np.nan)
        y = _stack([duals[i] for i in members], (columns,), np.nan)
        margin, residuals = lp_residuals_unchecked(wrenches, x, y, tolerance.residual)
        passed = lp_accepted_unchecked(margin, residuals, tolerance).tolist()
        for index, ok, value, row in zip(members, passed, margin.tolist(), residuals.tolist()):
            checks[index] = LPCheck(ok, value, tuple(row), tolerance)
    return checks  # type: ignore[return-value]  # every index belongs to one group


def _stack(arrays: Sequence[Array | None], shape: tuple[int, ...], fill: float, pad: bool = False) -> Array:
    """(n, *shape) of the arrays; a missing or misshapen one becomes all ``fill``. With
    ``pad``, a shorter first axis is padded with ``fill`` (a row-reduced W back to d rows)."""
    if all(a is not None and a.shape == shape for a in arrays):
        return np.array(arrays, dtype=np.float64).reshape((len(arrays),) + shape)
    out = np.full((len(arrays),) + shape, fill)
    for j, array in enumerate(arrays):
        if array is None:
            continue
        if array.shape == shape or (pad and array.shape[1:] == shape[1:] and array.shape[0] <= shape[0]):
            out[j, : array.shape[0]] = array
    return out


def _least_squares_normal(fit: Array, s: Array) -> Array:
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


def _dual_residual(fit: Array, yz: Array, s: Array, scale: Array) -> Array:
    stationarity = np.abs(np.einsum("nmk,nk->nm", fit, yz) - s).max(axis=1) / scale
    return np.maximum.reduce(
        [np.maximum(0.0, -s.min(axis=1)), np.abs(s.sum(axis=1) - 1.0), stationarity]
    )

