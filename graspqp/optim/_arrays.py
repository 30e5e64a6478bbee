"""Array conversion and validation for :class:`~graspqp.optim.qp.QPProblem`, and its stacked form.

Kept to a handful of whole-array numpy calls: a problem is built every control step, and
each numpy call costs ~1-3 µs on the machines this was measured on.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError

Array = NDArray[np.float64]

_constants: dict[tuple[float, int], Array] = {}
_identities: dict[int, Array] = {}


def constant(value: float, size: int) -> Array:
    """A cached read-only array filled with ``value`` (concatenate copies it anyway)."""
    array = _constants.get((value, size))
    if array is None:
        array = np.full(size, value)
        array.flags.writeable = False
        _constants[(value, size)] = array
    return array


def identity(n: int) -> Array:
    """A cached read-only n x n identity."""
    eye = _identities.get(n)
    if eye is None:
        eye = np.eye(n)
        eye.flags.writeable = False
        _identities[n] = eye
    return eye


def as_numeric(value: ArrayLike, name: str) -> Array:
    """``value`` as a float64 array (InvalidInputError naming ``name`` if it is not numeric)."""
    kind = getattr(getattr(value, "dtype", None), "kind", "f")  # an attribute read: this runs every step
    if kind not in "biuf":  # complex would lose its imaginary part (with a warning), strings would be parsed
        raise InvalidInputError(f"{name} must be a real numeric array, got dtype {value.dtype}", name)  # type: ignore[union-attr]
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a numeric array, got {type(value).__name__}", name) from None


def as_matrix(value: ArrayLike, name: str, cols: int) -> Array:
    """``value`` as an (m, cols) float64 array."""
    array = as_numeric(value, name)
    if array.ndim != 2 or array.shape[1] != cols:
        raise InvalidInputError(f"{name} must have shape (m, {cols}), got {array.shape}", name)
    return array


def as_vector(value: ArrayLike, name: str, length: int) -> Array:
    """``value`` as a (length,) float64 array (a row or column vector is flattened)."""
    array = as_numeric(value, name)
    if array.ndim == 2 and 1 in array.shape and array.size == length:
        array = array.reshape(length)  # a column or row vector: a common slip, not an error
    if array.ndim != 1 or array.shape[0] != length:
        raise InvalidInputError(f"{name} must have shape ({length},), got {array.shape}", name)
    return array


def _first_bad(array: Array, allowed_inf: float | None) -> tuple[int, ...] | None:
    bad = np.isnan(array) | (np.isinf(array) & (array != allowed_inf if allowed_inf is not None else True))
    where = np.argwhere(bad)
    return tuple(int(i) for i in where[0]) if where.size else None


def raise_first_bad(P: Array, q: Array, G: Array | None, h: Array | None, A: Array | None, b: Array | None,
                    lb: Array | None, ub: Array | None) -> None:
    """Say which argument made the fast validation fail (the slow path of __post_init__)."""
    for name, value, allowed in (("P", P, None), ("q", q, None), ("G", G, None), ("A", A, None), ("b", b, None),
                                 ("h", h, math.inf), ("lb", lb, -math.inf), ("ub", ub, math.inf)):
        if value is not None:
            index = _first_bad(value, allowed)
            if index is not None:
                allowed_text = "" if allowed is None else f" ({'+' if allowed > 0 else '-'}inf is allowed there)"
                raise InvalidInputError(
                    f"{name} contains NaN or an infinity{allowed_text}; first bad entry at index {index}", name
                )
    if lb is not None and ub is not None:
        j = int(np.argmax(lb > ub))
        raise InvalidInputError(
            f"lb > ub at index {j} ({lb[j]:.6g} > {ub[j]:.6g}): the bounds are inconsistent; "
            f"the limit builder should clip them before building the QP",
            "lb",
        )
    raise InvalidInputError("the problem data failed validation", None)  # pragma: no cover - unreachable


def stack_rows(P: Array, q: Array, G: Array | None, h: Array | None, A: Array | None, b: Array | None,
               lb: Array | None, ub: Array | None) -> tuple[Array, Array, Array, int, int, int]:
    """(M = [P; qᵀ; C], lo, up, n_box, n_ineq, n_eq) of converted arrays.

    The rows of C are box (the identity, only when ``lb`` or ``ub`` is given), G, A, with
    lo = [lb; −∞; b] and up = [ub; h; b] (:class:`~graspqp.optim.qp.StackedRows`).
    """
    n = P.shape[0]
    m = 0 if G is None else G.shape[0]
    p = 0 if A is None else A.shape[0]
    n_box = n if (lb is not None or ub is not None) else 0
    blocks, lows, ups = [P, q[None, :]], [], []
    if n_box:
        blocks.append(identity(n))
        lows.append(lb if lb is not None else constant(-math.inf, n))
        ups.append(ub if ub is not None else constant(math.inf, n))
    if m:
        blocks.append(G)
        lows.append(constant(-math.inf, m))
        ups.append(h)
    if p:
        blocks.append(A)
        lows.append(b)
        ups.append(b)
    M = np.concatenate(blocks)
    lo = np.concatenate(lows) if lows else np.empty(0)
    up = np.concatenate(ups) if ups else np.empty(0)
    return M, lo, up, n_box, m, p
