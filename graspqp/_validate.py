"""Input checks shared by every public entry point.

They turn numpy's shape and NaN surprises into :class:`~graspqp.errors.InvalidInputError`
messages that name the argument and say what was expected.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError
from .ranges import (  # noqa: F401  (re-exported: the ranges and as_positive live there, numpy-free)
    LAW_PARAMETER_MAX, LENGTH_MAX, LENGTH_MIN, MASS_MAX, MASS_MIN, MAX_BATCH, MAX_CONTACTS, MAX_EDGES,
    MAX_MOVE_MAX, MAX_NOISE_SAMPLES, MAX_RESTARTS, MAX_SAMPLES, MAX_SEED, MAX_STEPS, MAX_TOTAL_CONTACTS,
    MU_MAX, NULL_THRESHOLD_MAX, SOLVER_TOL_MAX, STEP_MAX, TOL_MAX, WEIGHT_MAX, as_positive,
)


def as_points(value: ArrayLike, name: str = "points", *, min_count: int = 1) -> NDArray[np.float64]:
    """Return ``value`` as a float (N, 3) array, accepting a single (3,) point.

    Raises:
        InvalidInputError: wrong shape, fewer than ``min_count`` rows, or non-finite entries.
    """
    array = as_float_array(value, name)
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
    if not np.isfinite(array).all():  # the method: np.all's dispatch costs ~1 µs a call, ~3 calls a step
        bad = np.argwhere(~np.isfinite(array))
        raise InvalidInputError(
            f"{name} contains NaN or inf (first at index {tuple(int(i) for i in bad[0])})", name
        )


def as_vector(value: ArrayLike, name: str, length: int | None = None) -> NDArray[np.float64]:
    """Return ``value`` as a finite 1-D float array (of ``length`` entries if given)."""
    array = as_float_array(value, name)
    if array.ndim != 1 or (length is not None and array.shape[0] != length):
        expected = f"({length},)" if length is not None else "(N,)"
        raise InvalidInputError(f"{name} must have shape {expected}, got {array.shape}", name)
    check_finite(array, name)
    return array


def as_float_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """``value`` as a float64 array; complex, string, object and empty-None input refused.

    numpy would drop an imaginary part silently (with a ComplexWarning) or parse strings
    ("1.5") as numbers; both hide a caller's mistake, so they are errors here.
    """
    if value is None or isinstance(value, (str, bytes)):
        raise InvalidInputError(f"{name} must be a numeric array, got {type(value).__name__}", name)
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"{name} must be a numeric array: {error}", name) from None
    if raw.dtype.kind not in "biuf":
        raise InvalidInputError(f"{name} must be a real numeric array, got dtype {raw.dtype}", name)
    return raw.astype(np.float64, copy=False)


def as_number(value: object, name: str, *, low: float, high: float, unit: str = "") -> float:
    """``value`` as a finite real float with low <= value <= high (bool, complex, str refused)."""
    if isinstance(value, (bool, np.bool_, str, bytes, complex, np.complexfloating)) or value is None:
        raise InvalidInputError(f"{name} must be a real number, got {value!r}", name)
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"{name} must be a real number, got {value!r}", name) from None
    if not (np.isfinite(number) and low <= number <= high):
        suffix = f" {unit}" if unit else ""
        raise InvalidInputError(f"{name} must be within [{low:g}, {high:g}]{suffix}, got {value!r}", name)
    return number


def as_count(value: object, name: str, *, low: int = 0, high: int = MAX_BATCH) -> int:
    """``value`` as an int with low <= value <= high (bool, float with a fraction, str refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer, float, np.floating)):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}", name)
    if isinstance(value, (float, np.floating)) and not (np.isfinite(value) and float(value).is_integer()):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}", name)
    number = int(value)
    if not low <= number <= high:
        raise InvalidInputError(f"{name} must be an integer within [{low}, {high}], got {value!r}", name)
    return number


def as_rng(rng: object, name: str = "rng") -> np.random.Generator:
    """A numpy Generator from a Generator, a non-negative int seed, or None (fresh entropy)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None:
        return np.random.default_rng()
    return np.random.default_rng(as_count(rng, name, high=2**63 - 1))


def as_length(value: object, name: str) -> float:
    """A length in metres within [LENGTH_MIN, LENGTH_MAX] = [10⁻⁶, 10³]."""
    return as_number(value, name, low=LENGTH_MIN, high=LENGTH_MAX, unit="m")


def as_position(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """A finite (3,) position whose coordinates are within ±LENGTH_MAX metres."""
    vector = as_vector(value, name, 3)
    if np.abs(vector).max() > LENGTH_MAX:
        raise InvalidInputError(f"{name} coordinates must be within ±{LENGTH_MAX:g} m, got {vector.tolist()}", name)
    return vector


def as_workspace(workspace: object) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """((3,) lower, (3,) upper) bounds of a position workspace, ±inf when ``workspace`` is None.

    Raises:
        InvalidInputError: not two 3-vectors, NaN, or lower ≥ upper somewhere.
    """
    lower, upper = np.full(3, -np.inf), np.full(3, np.inf)
    if workspace is None:
        return lower, upper
    try:
        lower = as_float_array(workspace[0], "workspace").reshape(3)  # type: ignore[index]
        upper = as_float_array(workspace[1], "workspace").reshape(3)  # type: ignore[index]
    except InvalidInputError:
        raise
    except (TypeError, ValueError, IndexError, KeyError):
        raise InvalidInputError("workspace must be ((3,) lower, (3,) upper) in metres", "workspace") from None
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower >= upper):
        raise InvalidInputError(f"workspace needs lower < upper, got {lower} and {upper}", "workspace")
    return lower, upper


def as_name(value: object, name: str) -> str:
    """``value`` as a non-empty string (a backend, kind or label name); anything else refused."""
    if not isinstance(value, str) or not value:
        raise InvalidInputError(f"{name} must be a non-empty string, got {value!r}", name)
    return value


def as_callable(value: object, name: str, *, optional: bool = False) -> object:
    """``value`` if it is callable (or None with ``optional``); anything else refused."""
    if (value is None and optional) or callable(value):
        return value
    raise InvalidInputError(f"{name} must be callable, got {type(value).__name__}", name)


def as_instance(value: object, kind: type | tuple[type, ...], name: str) -> object:
    """``value`` if it is an instance of ``kind``, else InvalidInputError naming ``name`` and the type wanted."""
    if isinstance(value, kind):
        return value
    wanted = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
    raise InvalidInputError(f"{name} must be a {wanted}, got {type(value).__name__}", name)


def as_path(value: object, name: str) -> "Path":
    """``value`` (a non-empty str or an os.PathLike) as a :class:`pathlib.Path`; anything else refused."""
    import os
    from pathlib import Path

    if isinstance(value, os.PathLike) or (isinstance(value, str) and value):
        return Path(value)
    raise InvalidInputError(f"{name} must be a path (a non-empty string or a Path), got {value!r}", name)


def as_sequence_of(value: object, kind: type | tuple[type, ...], name: str, *, min_count: int = 0,
                   max_count: int | None = None) -> list:
    """``value`` (a list or tuple) as a list whose every item is an instance of ``kind``.

    A string, a dict, an array or any other object is refused (a string would be read as
    its characters); so are fewer than ``min_count`` or more than ``max_count`` items, and
    the first item of another type is named by its index.
    """
    if not isinstance(value, (list, tuple)):
        raise InvalidInputError(f"{name} must be a list, got {type(value).__name__}", name)
    if len(value) < min_count or (max_count is not None and len(value) > max_count):
        bound = f"at least {min_count}" + (f" and at most {max_count}" if max_count is not None else "")
        raise InvalidInputError(f"{name} needs {bound} items, got {len(value)}", name)
    wanted = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
    for index, item in enumerate(value):
        if not isinstance(item, kind):
            raise InvalidInputError(f"{name}[{index}] must be a {wanted}, got {type(item).__name__}", name)
    return list(value)
