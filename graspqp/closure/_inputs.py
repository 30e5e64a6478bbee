"""Validation of grasp arrays, done once per call (and once per batch, not per grasp)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._linalg import cross, dot, norm
from .._validate import LENGTH_MAX, LENGTH_MIN, MAX_BATCH, MAX_CONTACTS, MAX_TOTAL_CONTACTS, as_float_array, check_finite
from ..errors import InvalidInputError
from ..surfaces.base import tangent_frame_unchecked as tangent_frame

# A normal (or a projected tangent) shorter than this has no direction.
_MIN_DIRECTION = 1e-9


@dataclass(frozen=True)
class GraspArrays:
    """Validated batch of B grasps with k contacts each (every array's first axis is B).

    Attributes:
        points: (B, k, 3) contact points in metres.
        normals: (B, k, 3) outward unit normals.
        tangent1, tangent2: (B, k, 3) tangents with t₁ × t₂ = n̂.
        center: (B, 3) torque reference point.
        length: (B,) characteristic length L > 0 in metres.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    tangent1: NDArray[np.float64]
    tangent2: NDArray[np.float64]
    center: NDArray[np.float64]
    length: NDArray[np.float64]

    @property
    def count(self) -> int:
        return int(self.points.shape[0])


def _check_coordinates(array: NDArray[np.float64], name: str) -> None:
    """Finite coordinates with |x| <= LENGTH_MAX metres (larger ones lose the torques' precision)."""
    check_finite(array, name)
    if array.size and np.abs(array).max() > LENGTH_MAX:
        raise InvalidInputError(
            f"{name} coordinates must be within ±{LENGTH_MAX:g} m, got {np.abs(array).max():.3g}", name
        )


def default_characteristic_length(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """(B,) max distance of the contacts from their centroid, for (B, k, 3) points.

    This is the fallback when no characteristic length is given; pass the object's own
    (``Surface.characteristic_length``: its max radius about its centroid) when known.
    """
    centroid = points.mean(axis=1, keepdims=True)
    return norm(points - centroid).max(axis=1)


def validate_grasps(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: ArrayLike | None = None,
    batched: bool,
) -> GraspArrays:
    """Check and normalise one grasp ((k, 3) arrays) or a batch ((B, k, 3) arrays).

    Normals are normalised; ``tangent1`` (if given) is projected onto each tangent plane
    and normalised, and t₂ = n̂ × t₁. ``center`` defaults to the contact centroid and
    ``characteristic_length`` to :func:`default_characteristic_length`.

    Raises:
        InvalidInputError: wrong shapes or dtypes (complex, strings), fewer than two or more
            than MAX_CONTACTS = 128 contacts, more than MAX_BATCH grasps, NaN/inf, coordinates
            of points or center beyond ±10³ m, zero normals, a tangent parallel to its normal,
            or a characteristic length outside [10⁻⁶, 10³] m.
    """
    p, n = _contacts(points, normals, batched)
    t1, t2 = _tangents(tangent1, n, batched)
    c = _center(center, p, batched)
    length = _length(characteristic_length, p)
    return GraspArrays(points=p, normals=n, tangent1=t1, tangent2=t2, center=c, length=length)


def _contacts(points: ArrayLike, normals: ArrayLike, batched: bool) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(B, k, 3) finite points and unit normals."""
    ndim = 3 if batched else 2
    expected = "(B, k, 3)" if batched else "(k, 3)"
    p = as_float_array(points, "points")
    n = as_float_array(normals, "normals")
    for name, array in (("points", p), ("normals", n)):
        if array.ndim != ndim or array.shape[-1] != 3:
            raise InvalidInputError(f"{name} must have shape {expected}, got {array.shape}", name)
    if p.shape != n.shape:
        raise InvalidInputError(
            f"points and normals must have the same shape, got {p.shape} and {n.shape}", "normals"
        )
    if p.shape[-2] < 2:
        raise InvalidInputError(
            f"a grasp needs at least two contacts, got {p.shape[-2]}", "points"
        )
    if p.shape[-2] > MAX_CONTACTS:
        raise InvalidInputError(
            f"a grasp may have at most {MAX_CONTACTS} contacts (MAX_CONTACTS), got {p.shape[-2]}", "points"
        )
    if batched and p.shape[0] > MAX_BATCH:
        raise InvalidInputError(f"at most {MAX_BATCH} grasps per call (MAX_BATCH), got {p.shape[0]}", "points")
    if batched and p.shape[0] * p.shape[1] > MAX_TOTAL_CONTACTS:
        raise InvalidInputError(
            f"at most {MAX_TOTAL_CONTACTS} contacts over a batch (MAX_TOTAL_CONTACTS), got {p.shape[0] * p.shape[1]}",
            "points",
        )
    if not batched:
        p, n = p[None], n[None]
    _check_coordinates(p, "points")
    check_finite(n, "normals")
    length_n = norm(n)
    if np.any(length_n < _MIN_DIRECTION):
        bad = tuple(int(i) for i in np.argwhere(length_n < _MIN_DIRECTION)[0])
        where = bad if batched else bad[1:]
        raise InvalidInputError(
            f"normals must be non-zero (outward surface normals); normal {where} has length "
            f"{length_n[bad]:.3g}",
            "normals",
        )
    return p, n / length_n[..., None]


def _tangents(
    tangent1: ArrayLike | None, n: NDArray[np.float64], batched: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(t₁, t₂) for (B, k, 3) unit normals: the default frame, or t₁ projected and normalised."""
    if tangent1 is None:
        return tangent_frame(n)
    t = as_float_array(tangent1, "tangent1")
    if not batched:
        t = t[None]
    if t.shape != n.shape:
        raise InvalidInputError(
            f"tangent1 must have the shape of normals {n.shape[int(not batched):]}, "
            f"got {t.shape[int(not batched):]}",
            "tangent1",
        )
    check_finite(t, "tangent1")
    t = t - dot(t, n)[..., None] * n
    length_t = norm(t)
    if np.any(length_t < _MIN_DIRECTION):
        raise InvalidInputError(
            "tangent1 must not be parallel to its normal (it is projected onto the tangent plane)",
            "tangent1",
        )
    t1 = t / length_t[..., None]
    return t1, cross(n, t1)


def _center(center: ArrayLike | None, p: NDArray[np.float64], batched: bool) -> NDArray[np.float64]:
    """(B, 3) torque reference points (default: each grasp's contact centroid)."""
    count = p.shape[0]
    if center is None:
        return p.mean(axis=1)
    c = as_float_array(center, "center")
    if c.shape == (3,):
        c = np.broadcast_to(c, (count, 3))
    if c.shape != (count, 3):
        shape = f"(3,) or ({count}, 3)" if batched else "(3,)"
        raise InvalidInputError(f"center must have shape {shape}, got {c.shape}", "center")
    _check_coordinates(c, "center")
    return c


def _length(characteristic_length: ArrayLike | None, p: NDArray[np.float64]) -> NDArray[np.float64]:
    """(B,) characteristic lengths L > 0 (default: :func:`default_characteristic_length`)."""
    count = p.shape[0]
    if characteristic_length is None:
        length = default_characteristic_length(p)
        scale = np.abs(p).max(axis=(1, 2))
        degenerate = length <= 1e-12 * np.maximum(scale, 1e-300)
        if np.any(degenerate):
            raise InvalidInputError(
                "all contacts of a grasp coincide, so no characteristic length can be derived "
                "from them; pass characteristic_length= (e.g. the object's radius)",
                "characteristic_length",
            )
        return length
    length = as_float_array(characteristic_length, "characteristic_length")
    if length.ndim == 0:
        length = np.full(count, float(length))
    if length.shape != (count,):
        raise InvalidInputError(
            f"characteristic_length must be a number or shape ({count},), got {length.shape}",
            "characteristic_length",
        )
    if not np.all(np.isfinite(length)) or np.any(length < LENGTH_MIN) or np.any(length > LENGTH_MAX):
        raise InvalidInputError(
            f"characteristic_length must be within [{LENGTH_MIN:g}, {LENGTH_MAX:g}] m, got {characteristic_length!r}",
            "characteristic_length",
        )
    return length
