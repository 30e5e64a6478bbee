"""The primitive wrench matrix W of a grasp.

For k contacts at points pᵢ with a contact model of g generators (f, τ) per contact
(:mod:`graspqp.closure.contacts`), W is the 6 x M matrix (M = k·g) whose column
``i·g + j`` is the wrench of generator j of contact i about the reference point c::

    w = ( f ,  ((pᵢ − c) × f + τ n̂ᵢ) / L )

* c is the contact centroid unless ``center`` is given (force closure does not depend on
  it; ε does).
* L is the characteristic length that makes torques commensurate with forces. Pass the
  object's own (its max radius about its centroid, ``Surface.characteristic_length``, as
  GraspIt! does). When it is not given, the fallback is the largest distance of the
  contacts from their centroid (:func:`graspqp.closure._inputs.default_characteristic_length`),
  which equals the object's radius for contacts on a great circle of a sphere.

Forces carry unit normal force per generator, so W is dimensionless: scaling the object and
the contacts by s (and L with them, as both defaults do) leaves W unchanged, hence the
verdict and ε too.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._linalg import cross
from ._inputs import GraspArrays, validate_grasps
from .contacts import ContactModel
from .settings import ClosureSettings

__all__ = ["wrench_matrix", "primitive_wrench_matrix", "primitive_wrench_matrix_batch"]


def wrench_matrix(grasps: GraspArrays, model: ContactModel) -> NDArray[np.float64]:
    """(B, 6, M) primitive wrench matrices of validated grasps (see the module docstring)."""
    forces = model.forces(grasps.normals, grasps.tangent1, grasps.tangent2)  # (B, k, g, 3)
    inverse_length = 1.0 / grasps.length
    arms = (grasps.points - grasps.center[:, None, :]) * inverse_length[:, None, None]
    torques = cross(arms[:, :, None, :], forces)
    torsion = model.torsions(grasps.length) * inverse_length[:, None]  # (B, g): τ / L
    if np.any(torsion):
        torques = torques + torsion[:, None, :, None] * grasps.normals[:, :, None, :]
    count, contacts, generators = forces.shape[:3]
    columns = np.concatenate([forces, torques], axis=-1).reshape(count, contacts * generators, 6)
    return np.ascontiguousarray(columns.transpose(0, 2, 1))


def primitive_wrench_matrix_batch(
    points: ArrayLike,
    normals: ArrayLike,
    settings: ClosureSettings | None = None,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: ArrayLike | None = None,
    **overrides: Any,
) -> NDArray[np.float64]:
    """(B, 6, M) primitive wrench matrices for (B, k, 3) contact points and outward normals.

    Arguments are those of :func:`primitive_wrench_matrix`, with a leading batch axis on
    ``points``, ``normals`` and ``tangent1``; ``center`` may be (3,) or (B, 3) and
    ``characteristic_length`` a number or (B,).
    """
    model = ClosureSettings.resolve(settings, overrides).model
    grasps = validate_grasps(
        points, normals, tangent1=tangent1, center=center,
        characteristic_length=characteristic_length, batched=True,
    )
    return wrench_matrix(grasps, model)


def primitive_wrench_matrix(
    points: ArrayLike,
    normals: ArrayLike,
    settings: ClosureSettings | None = None,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: float | None = None,
    **overrides: Any,
) -> NDArray[np.float64]:
    """(6, M) primitive wrench matrix of one grasp.

    Args:
        points: (k, 3) contact points in metres, k >= 2.
        normals: (k, 3) **outward** surface normals (normalised here); forces push along −n̂.
        settings: the contact model: μ, "soft"/"hard" (or a
            :class:`~graspqp.closure.contacts.ContactModel`), torsion γ in metres, cone
            edges m ≥ 3, phase of the first edge from t₁ (default ``ClosureSettings()``).
        tangent1: optional (k, 3) first tangents (default
            :func:`graspqp.surfaces.base.tangent_frame`).
        center: torque reference point (default: the contact centroid).
        characteristic_length: L in metres (default: max contact distance from the centroid).
        **overrides: ``mu``, ``contact``, ``torsion``, ``edges``, ``phase`` — replace that
            field of ``settings``.

    Raises:
        InvalidInputError: bad shapes or values (see :func:`validate_grasps`).
        UnknownNameError: unknown contact model.
        TypeError: a keyword that is not a closure setting.
    """
    model = ClosureSettings.resolve(settings, overrides).model
    grasps = validate_grasps(
        points, normals, tangent1=tangent1, center=center,
        characteristic_length=characteristic_length, batched=False,
    )
    return wrench_matrix(grasps, model)[0]
