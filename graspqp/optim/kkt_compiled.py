"""The QP re-check in one compiled call: the passing case of :func:`~graspqp.optim.kkt.check_qp_unchecked`.

The step QP is re-checked every control step, and the numpy check spends ~25 µs in some 25
small numpy calls on a 7-variable problem. :func:`check_qp_compiled` runs the same test (the
module docstring of :mod:`graspqp.optim.kkt`: feasibility of every stacked row and the box
within ``tol.primal · s``, and KKT stationarity with the solver's multipliers, each kept only
where its complementarity ``|yᵢ| σᵢ`` is within the allowance) in one numba kernel
(:func:`qp_check_kernel`) and builds the same :class:`~graspqp.optim.solution.QPCheck`.

Only a pass is decided here. Whatever the kernel does not pass — no point, a wrong shape,
non-finite entries, a violated row, multipliers that fail (the numpy check then computes its
own by non-negative least squares), no multipliers at all — is re-checked by the numpy check,
whose verdict and reason are returned; so every failure reads exactly as before, and the
compiled path can only pass what the numpy test passes up to rounding (the products are
summed in another order than BLAS's: the residuals agree to ~1e-16 relative, tested on the
recorded step problems to 1e-12).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
from numpy.typing import NDArray

from .._jit import numba_enabled
from .kkt import check_qp_unchecked
from .solution import QPCheck, QPDuals
from .tolerance import Tolerance

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .qp import QPProblem

__all__ = ["check_qp_compiled", "compiled_qp_check", "qp_check_kernel"]

_HUGE = 1e300  # as in kkt: an infinite slack where 0 · inf would be NaN
#: Entries of the kernel's ``results``.
_PASSED, _VIOLATION, _XPX, _QX, _STATIONARITY, _SCALE, _P_MAX, _Q_MAX = range(8)


def qp_check_kernel(M: Any, lo: Any, up: Any, x: Any, y: Any, n: int, n_box: int, primal: float,
                    optimality: float, Px: Any, slack_up: Any, slack_lo: Any, kept: Any, results: Any) -> None:
    """The duals test of :mod:`graspqp.optim.kkt` on the stacked rows: fills ``Px`` (n,), the
    slacks (k,), the kept multipliers (k,) and ``results`` (passed, violation, xᵀPx, qᵀx,
    relative stationarity, s, max|Pᵢⱼ|, max|qᵢ|)."""
    rows = lo.shape[0]
    # s = max(1, largest finite |entry| of the box sides and the upper sides); max|Pᵢⱼ| = max diag P.
    finite_max = 0.0
    for i in range(n_box):
        value = abs(lo[i])
        if value < math.inf and value > finite_max:
            finite_max = value
    for i in range(rows):
        value = abs(up[i])
        if value < math.inf and value > finite_max:
            finite_max = value
    scale = max(1.0, finite_max)
    p_max = 0.0
    q_max = 0.0
    for i in range(n):
        if M[i, i] > p_max:
            p_max = M[i, i]
        if abs(M[n, i]) > q_max:
            q_max = abs(M[n, i])
    xPx = 0.0
    px_max = 0.0
    for i in range(n):
        total = 0.0
        for j in range(n):
            total += M[i, j] * x[j]
        Px[i] = total
        xPx += x[i] * total
        if abs(total) > px_max:
            px_max = abs(total)
    qx = 0.0
    for j in range(n):
        qx += M[n, j] * x[j]
    violation = 0.0
    for i in range(rows):
        total = 0.0
        for j in range(n):
            total += M[n + 1 + i, j] * x[j]
        slack_up[i] = up[i] - total
        slack_lo[i] = total - lo[i]
        if not (slack_up[i] == slack_up[i] and slack_lo[i] == slack_lo[i]):
            violation = math.nan  # inf − inf: x astronomically far out (the numpy check says so)
        elif violation == violation and -min(slack_up[i], slack_lo[i]) > violation:
            violation = -min(slack_up[i], slack_lo[i])
    stationary_scale = max(px_max, q_max)
    allowed_residual = optimality * stationary_scale + p_max * primal * scale
    allowed_gap = optimality * (abs(xPx) + abs(qx)) + p_max * (primal * scale) ** 2
    for i in range(rows):
        side = slack_up[i] if y[i] > 0 else slack_lo[i]
        side = min(side, _HUGE)
        kept[i] = y[i] if abs(y[i]) * side <= allowed_gap else 0.0
    residual = 0.0
    for j in range(n):
        total = Px[j] + M[n, j]
        for i in range(rows):
            total += kept[i] * M[n + 1 + i, j]
        if abs(total) > residual:
            residual = abs(total)
    results[_VIOLATION], results[_XPX], results[_QX] = violation, xPx, qx
    results[_SCALE], results[_P_MAX], results[_Q_MAX] = scale, p_max, q_max
    if stationary_scale > 0:
        results[_STATIONARITY] = residual / stationary_scale
    else:
        results[_STATIONARITY] = 0.0 if residual == 0 else math.inf
    passed = violation <= primal * scale and residual <= allowed_residual and violation == violation
    results[_PASSED] = 1.0 if passed else 0.0


_KERNEL: list[Callable[..., None]] = []


def compiled_qp_check() -> Callable[..., None] | None:
    """:func:`qp_check_kernel` compiled (numba), or None without numba or with ``GRASPQP_NO_JIT``."""
    if not numba_enabled():
        return None
    if not _KERNEL:
        import numba

        _KERNEL.append(numba.njit(cache=True, nogil=True)(qp_check_kernel))
    return _KERNEL[0]


def check_qp_compiled(problem: "QPProblem", x: NDArray[np.float64] | None, duals: QPDuals | None, tol: Tolerance,
                      kernel: Callable[..., None]) -> QPCheck:
    """:func:`~graspqp.optim.kkt.check_qp_unchecked` with its passing case compiled (module docstring)."""
    st = problem.stacked
    n = problem.P.shape[0]
    if (x is None or duals is None or not isinstance(x, np.ndarray) or x.dtype != np.float64 or x.shape != (n,)
            or duals.y.shape != st.lo.shape or not math.isfinite(float(np.add.reduce(x)))):
        return check_qp_unchecked(problem, x, duals, tol)
    rows = st.lo.shape[0]
    buffer = np.empty(n + 3 * rows + 8)  # one allocation, five views
    Px, slack_up, slack_lo = buffer[:n], buffer[n : n + rows], buffer[n + rows : n + 2 * rows]
    kept, results = buffer[n + 2 * rows : n + 3 * rows], buffer[n + 3 * rows :]
    kernel(st.M, st.lo, st.up, x, duals.y, n, st.n_box, tol.primal, tol.optimality, Px, slack_up, slack_lo, kept,
           results)
    if results[_PASSED] != 1.0:
        return check_qp_unchecked(problem, x, duals, tol)
    if "_scales" not in problem.__dict__:  # the cached property, as the numpy check would have set it
        problem.__dict__["_scales"] = (float(results[_SCALE]), float(results[_P_MAX]), float(results[_Q_MAX]))
    return QPCheck(
        problem=problem, x=x, Px=Px, qx=float(results[_QX]), xPx=float(results[_XPX]), slack_up=slack_up,
        slack_lo=slack_lo, passed=True, reason="", primal_residual=float(results[_VIOLATION]),
        stationarity=float(results[_STATIONARITY]), optimality_method="duals",
        multipliers=QPDuals(kept, st.n_box, st.n_ineq, st.n_eq), tolerance=tol,
    )
