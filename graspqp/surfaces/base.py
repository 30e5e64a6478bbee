"""The surface family: what every object surface answers, and the batch it answers in.

A :class:`Surface` is the surface the *fingertip centre* moves on. For point contacts
(``fingertip_radius == 0``) that is the object's own surface; for a rounded fingertip of
radius rho it is the extruded (offset) surface ``S_rho = {x : dist(x, object) = rho}``
(paper, Fig. 2). Both share one outward normal field, so the control laws never need
to know which one they are on.

Conventions (every surface keeps them; tested in ``tests/surfaces/``):

* ``normal`` is the **outward** unit normal n̂.
* ``(tangent1, tangent2, normal)`` is orthonormal and right-handed: t₁ × t₂ = n̂.
* ``curvature`` is the 2x2 shape operator K in (t₁, t₂), positive on convex surfaces,
  defined by ∂n̂/∂u = (t₁, t₂) K, where u are arc-length coordinates along t₁, t₂.
* ``distance`` is signed: positive outside the object, negative inside.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_float_array, as_points, check_finite
from ..errors import InvalidInputError

__all__ = ["Surface", "SurfacePoint", "tangent_frame", "tangent_frame_unchecked"]


@dataclass(frozen=True)
class SurfacePoint:
    """A batch of N surface queries (every array's first axis is N).

    Attributes:
        point: (N, 3) closest point on this surface (the fingertip centre's surface).
        contact: (N, 3) physical contact point on the object: ``point - rho * normal``
            (equal to ``point`` for point contacts).
        normal: (N, 3) outward unit normal n̂.
        tangent1: (N, 3) first tangent t₁.
        tangent2: (N, 3) second tangent t₂ = n̂ × t₁.
        curvature: (N, 2, 2) symmetric shape operator K in (t₁, t₂).
        distance: (N,) signed distance of the *query* point from this surface.
        feature: (N,) integer feature id (mesh triangle for offset surfaces, -1 for
            analytic ones); pass it back as ``hint`` to warm-start the next query.
    """

    point: NDArray[np.float64]
    contact: NDArray[np.float64]
    normal: NDArray[np.float64]
    tangent1: NDArray[np.float64]
    tangent2: NDArray[np.float64]
    curvature: NDArray[np.float64]
    distance: NDArray[np.float64]
    feature: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.point.shape[0])

    @property
    def frame(self) -> NDArray[np.float64]:
        """(N, 3, 3) rotation matrices whose columns are (t₁, t₂, n̂)."""
        return np.stack([self.tangent1, self.tangent2, self.normal], axis=-1)

    @property
    def tangents(self) -> NDArray[np.float64]:
        """(N, 3, 2) matrices whose columns are (t₁, t₂)."""
        return np.stack([self.tangent1, self.tangent2], axis=-1)


# (e_k × n) = _AXIS_CROSS[k] n: the cross-product matrices of the coordinate axes.
_AXIS_CROSS = np.array(
    [
        [[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
    ]
)
_AXES = np.eye(3)


def tangent_frame_unchecked(normals: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Right-handed tangents (t₁, t₂) for (..., 3) unit normals, so that t₁ × t₂ = n̂.

    With e the coordinate axis least aligned with n̂ (never degenerate):
    t₁ = e × n̂ / ‖e × n̂‖ and t₂ = n̂ × t₁ = (e − n̂ (n̂·e)) / ‖e × n̂‖, ‖e × n̂‖ = √(1 − (n̂·e)²).
    The control laws and closure tests are invariant to this choice; tests check that.
    For a finite float (..., 3) array of unit normals (not validated: :func:`tangent_frame` is).
    """
    axis = np.argmin(np.abs(normals), axis=-1)
    along = np.take_along_axis(normals, axis[..., None], axis=-1)
    length = np.sqrt(1.0 - along * along)
    tangent1 = (_AXIS_CROSS[axis] @ normals[..., None])[..., 0] / length
    tangent2 = (_AXES[axis] - normals * along) / length
    return tangent1, tangent2


def tangent_frame(normals: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`tangent_frame_unchecked` after checking ``normals``: a finite real (..., 3) array of unit vectors.

    Raises:
        InvalidInputError: another shape or dtype, NaN or inf, or a norm off 1 by more than 10⁻³.
    """
    array = as_float_array(normals, "normals")
    if array.ndim < 1 or array.shape[-1] != 3:
        raise InvalidInputError(f"normals must have shape (..., 3), got {array.shape}", "normals")
    check_finite(array, "normals")
    if array.size and np.abs(np.linalg.norm(array, axis=-1) - 1.0).max() > 1e-3:
        raise InvalidInputError("normals must be unit vectors (norms within 1e-3 of 1)", "normals")
    return tangent_frame_unchecked(array)


class Surface(ABC):
    """Base class of every surface a fingertip centre can move on.

    Subclasses implement :meth:`_query` on a validated (N, 3) array; the public
    :meth:`query` validates input once for all of them.

    Attributes:
        fingertip_radius: rho, the offset between the object and this surface (0 for
            point contacts).
        is_convex: whether the object is convex (the paper's convergence theorems need it;
            the code runs on any object).
    """

    fingertip_radius: float = 0.0
    is_convex: bool = True

    def query(self, points: ArrayLike, hint: ArrayLike | None = None) -> SurfacePoint:
        """Closest surface point, frame, curvature and signed distance for each point.

        Args:
            points: (N, 3) or (3,) query points in metres.
            hint: optional (N,) feature ids from a previous query of nearby points
                (warm start; ignored by analytic surfaces).

        Raises:
            InvalidInputError: if ``points`` is not (N, 3) or holds NaN/inf.
        """
        array = as_points(points, "points")
        hint_array = None if hint is None else np.asarray(hint, dtype=np.int64).reshape(-1)
        if hint_array is not None and hint_array.shape[0] != array.shape[0]:
            hint_array = None
        return self._query(array, hint_array)

    @abstractmethod
    def _query(self, points: NDArray[np.float64], hint: NDArray[np.int64] | None) -> SurfacePoint:
        """Answer :meth:`query` for validated (N, 3) points."""

    def prefer_compiled(self) -> bool:
        """Answer later queries with a compiled kernel where this surface has one and numba is in
        use (a refinement of many steps opts in; the answers are the default path's, bit for
        bit). Returns whether one is in use: none by default."""
        return False

    def touching(self, point: ArrayLike, tolerance: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """What a fingertip centred at ``point`` touches: ((m, 3) contact points, (m, 3) normals).

        Every part of the object within ρ + ``tolerance`` of the centre, one row per distinct
        normal (x − p)/‖x − p‖. A smooth surface touches at one point: the default returns the
        query's contact and normal. Offset surfaces of meshes override it (a fingertip in a
        groove of the offset surface touches two faces, in a pocket more).
        """
        query = self.query(np.asarray(point, dtype=np.float64).reshape(1, 3))
        return query.contact.copy(), query.normal.copy()

    def signed_distance(self, points: ArrayLike) -> NDArray[np.float64]:
        """(N,) signed distance from this surface: > 0 outside, < 0 inside."""
        return self.query(points).distance

    def project(self, points: ArrayLike) -> NDArray[np.float64]:
        """(N, 3) closest points on this surface."""
        return self.query(points).point

    @property
    @abstractmethod
    def centroid(self) -> NDArray[np.float64]:
        """(3,) centroid of the object (volume centroid where known)."""

    @property
    @abstractmethod
    def characteristic_length(self) -> float:
        """The object's largest distance from its centroid to its surface, in metres.

        Used to scale torques (closure quality) and to make step sizes and tolerances
        independent of the object's size.
        """

    @property
    @abstractmethod
    def bounds(self) -> NDArray[np.float64]:
        """(2, 3) axis-aligned bounds of this (offset) surface: min row, max row."""

    @abstractmethod
    def sample(self, count: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        """(count, 3) random points on this surface (seeded with ``rng``)."""

    def describe(self) -> str:
        """One line naming the surface and its size, for logs and reports."""
        return f"{type(self).__name__}(rho={self.fingertip_radius:g})"
