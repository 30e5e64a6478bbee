"""The re-checks of :mod:`graspqp.optim.kkt` as public entry points that check their arguments first.

The solver chain calls the ``*_unchecked`` functions of :mod:`~graspqp.optim.kkt` with what it
built itself; a caller's arguments are checked here (types, shapes, dtypes), then passed on.
The tests themselves (the KKT conditions of the QP, the LP's certified margin and residuals)
are documented there.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_float_array, as_instance, as_positive, check_finite
from ..errors import InvalidInputError
from .kkt import check_lp_batch_unchecked, check_qp_unchecked, lp_accepted_unchecked, lp_residuals_unchecked
from .solution import RESIDUAL_NAMES, LPCheck, QPCheck, QPDuals
from .tolerance import DEFAULT_LP_TOLERANCE, RECHECK_TOL, LPTolerance, Tolerance

if TYPE_CHECKING:  # pragma: no cover - typing only
    from .lp import LPProblem
    from .qp import QPProblem

Array = NDArray[np.float64]

__all__ = ["check_lp_batch", "check_qp", "lp_accepted", "lp_residuals"]


def _real_or_none(value: object) -> Array | None:
    """A candidate point or multipliers as a float array, or None when it is not real numbers
    (the re-check then fails it, as it does a missing one)."""
    if value is None or isinstance(value, (str, bytes)):
        return None
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        return None
    return array.astype(np.float64) if array.dtype.kind in "biuf" else None


def check_qp(problem: "QPProblem", x: ArrayLike | None, duals: QPDuals | None, tol: Tolerance) -> QPCheck:
    """Re-check a candidate QP solution x (the test in the module docstring).

    None, a wrong shape, non-real or non-finite entries give a failed check, not an exception.

    Raises:
        InvalidInputError: ``problem`` not a QPProblem, ``duals`` not a QPDuals (or None),
            ``tol`` not a Tolerance.
    """
    from .qp import QPProblem  # qp imports this module

    as_instance(problem, QPProblem, "problem")
    if duals is not None:
        as_instance(duals, QPDuals, "duals")
    as_instance(tol, Tolerance, "tol")
    point = _real_or_none(x)
    if point is None and x is not None:
        return QPCheck.failure(problem, "the point is not an array of real numbers", tol)
    return check_qp_unchecked(problem, point, duals, tol)


def _as_stack(value: ArrayLike, name: str, ndim: int) -> Array:
    array = as_float_array(value, name)
    if array.ndim != ndim:
        raise InvalidInputError(f"{name} must have {ndim} dimensions, got shape {array.shape}", name)
    return array


def lp_residuals(wrenches: Array, x: Array, duals: Array, tol: float = RECHECK_TOL) -> tuple[Array, Array]:
    """:func:`lp_residuals_unchecked` (certified margins (n,), residuals (n, 6)) after checking shapes.

    Raises:
        InvalidInputError: W not a finite (n, r, M) array, x not (n, M+1), duals not (n, M)
            (NaN allowed in x and duals: a backend that gave none), tol not > 0.
    """
    w = _as_stack(wrenches, "wrenches", 3)
    check_finite(w, "wrenches")
    n, _, columns = w.shape
    points, multipliers = _as_stack(x, "x", 2), _as_stack(duals, "duals", 2)
    if points.shape != (n, columns + 1):
        raise InvalidInputError(f"x must have shape ({n}, {columns + 1}), got {points.shape}", "x")
    if multipliers.shape != (n, columns):
        raise InvalidInputError(f"duals must have shape ({n}, {columns}), got {multipliers.shape}", "duals")
    return lp_residuals_unchecked(w, points, multipliers, as_positive(tol, "tol"))


def lp_accepted(margin: Array, residuals: Array, tolerance: LPTolerance = DEFAULT_LP_TOLERANCE) -> NDArray[np.bool_]:
    """:func:`lp_accepted_unchecked` after checking margin (n,), residuals (n, 6) and the tolerance.

    Raises:
        InvalidInputError: another shape, a non-real dtype, or a tolerance that is not an LPTolerance.
    """
    margins, rows = _as_stack(margin, "margin", 1), _as_stack(residuals, "residuals", 2)
    if rows.shape != (margins.shape[0], len(RESIDUAL_NAMES)):
        raise InvalidInputError(f"residuals must have shape ({margins.shape[0]}, {len(RESIDUAL_NAMES)}), "
                                f"got {rows.shape}", "residuals")
    return lp_accepted_unchecked(margins, rows, as_instance(tolerance, LPTolerance, "tolerance"))


def check_lp_batch(problems: Sequence["LPProblem"], points: Sequence[Array | None], duals: Sequence[Array | None],
                   tolerance: LPTolerance = DEFAULT_LP_TOLERANCE) -> list[LPCheck]:
    """:func:`check_lp_batch_unchecked` after checking the arguments; a point or multipliers
    that are not real numbers count as missing (rejected), as a misshapen one does.

    Raises:
        InvalidInputError: ``problems`` not a list of LPProblem, ``points``/``duals`` not lists
            of the same length, ``tolerance`` not an LPTolerance.
    """
    from .lp import LPProblem  # lp imports this module

    for value, name in ((problems, "problems"), (points, "points"), (duals, "duals")):
        if not isinstance(value, (list, tuple)):
            raise InvalidInputError(f"{name} must be a list, got {type(value).__name__}", name)
    for problem in problems:
        as_instance(problem, LPProblem, "problems")
    if not len(points) == len(duals) == len(problems):
        raise InvalidInputError(f"problems, points and duals must have one entry each per LP, got {len(problems)}, "
                                f"{len(points)} and {len(duals)}", "points")
    as_instance(tolerance, LPTolerance, "tolerance")
    return check_lp_batch_unchecked(problems, [_real_or_none(p) for p in points], [_real_or_none(d) for d in duals],
                                    tolerance)
