"""Input checks shared by every public entry point.

They turn numpy's shape and NaN surprises into :class:`~graspqp.errors.InvalidInputError`
messages that name the argument and say what was expected.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError


def as_points(value: ArrayLike, name: str = "points", *, min_count: int = 1) -> NDArray[np.float64]:
    """Return ``value`` as a float (N, 3) array, accepting a single (3,) point.

    Raises:
        InvalidInputError: wrong shape, fewer than ``min_count`` rows, or non-finite entries.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"{name} must be numeric, got {type(value).__name__}: {error}", name) from None
    if array.ndim == 1 and array.shape[0] == 3:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise InvalidInputError(f"{name} must have shape (N, 3), got {array.shape}", name)
    if array.shape[0] < min_count:
        raise InvalidInputError(f"{name} needs at least {min_count} rows, got {array.shape[0]}", name)
    check_finite(array, name)
    return array


def check_finite(array: NDArray[np.float64], name: str) -> None:
    """Raise :class:`InvalidInputError` if ``array`` holds NaN or inf, saying where."""
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))
        raise InvalidInputError(
            f"{name} contains NaN or inf (first at index {tuple(int(i) for i in bad[0])})", name
        )


def as_positive(value: float, name: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float that is > 0 (or >= 0 with ``allow_zero``)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}", name) from None
    if not np.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(f"{name} must be finite and {bound}, got {value!r}", name)
    return number


def as_vector(value: ArrayLike, name: str, length: int | None = None) -> NDArray[np.float64]:
    """Return ``value`` as a finite 1-D float array (of ``length`` entries if given)."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be numeric, got {value!r}", name) from None
    if array.ndim != 1 or (length is not None and array.shape[0] != length):
        expected = f"({length},)" if length is not None else "(N,)"
        raise InvalidInputError(f"{name} must have shape {expected}, got {array.shape}", name)
    check_finite(array, name)
    return array
