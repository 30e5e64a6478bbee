"""SO(3) helpers for floating bases: hat map, exponential and logarithm (rotation vectors).

Batched over leading axes where useful; written with plain arithmetic because
``scipy.spatial.transform.Rotation`` costs tens of microseconds per call, which matters
inside the control loop.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["skew", "exp_so3", "log_so3", "rotation_matrix", "rotation_vector", "cross_matrix"]

Array = NDArray[np.float64]

# Below this angle the series forms of sin θ / θ and (1 − cos θ) / θ² are used.
_SMALL_ANGLE = 1e-6


def skew(vector: Array) -> Array:
    """(..., 3, 3) matrices [v]× with [v]× w = v × w, for (..., 3) vectors."""
    vector = np.asarray(vector, dtype=np.float64)
    x, y, z = vector[..., 0], vector[..., 1], vector[..., 2]
    zero = np.zeros_like(x)
    return np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2
    )


def exp_so3(rotation_vector: Array) -> Array:
    """(..., 3, 3) rotation matrices exp([r]×) of (..., 3) rotation vectors (Rodrigues)."""
    r = np.asarray(rotation_vector, dtype=np.float64)
    angle = np.sqrt(np.sum(r * r, axis=-1))
    small = angle < _SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    square = angle * angle
    # sin θ / θ and (1 − cos θ) / θ², with their Taylor series near 0.
    first = np.where(small, 1.0 - square / 6.0, np.sin(safe) / safe)
    second = np.where(small, 0.5 - square / 24.0, (1.0 - np.cos(safe)) / (safe * safe))
    K = skew(r)
    eye = np.broadcast_to(np.eye(3), K.shape)
    return eye + first[..., None, None] * K + second[..., None, None] * (K @ K)


def log_so3(rotation: Array) -> Array:
    """(..., 3) rotation vectors r with exp([r]×) = R and ‖r‖ ≤ π, for (..., 3, 3) rotations.

    Near θ = π the antisymmetric part 2 sin θ [a]× vanishes; the axis a is then read from
    the symmetric part, (R + Rᵀ)/2 − cos θ I = (1 − cos θ) a aᵀ.
    """
    R = np.asarray(rotation, dtype=np.float64)
    trace = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    cos_angle = np.clip((trace - 1.0) / 2.0, -1.0, 1.0)
    antisymmetric = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    sin_angle = 0.5 * np.sqrt(np.sum(antisymmetric * antisymmetric, axis=-1))
    # atan2 keeps θ accurate near 0 and π, where arccos of the trace loses half the digits.
    angle = np.arctan2(sin_angle, cos_angle)
    small = angle < _SMALL_ANGLE
    near_pi = angle > np.pi - 1e-4
    scale = np.where(small, 0.5 + angle * angle / 12.0, angle / (2.0 * np.where(small | near_pi, 1.0, sin_angle)))
    result = scale[..., None] * antisymmetric
    if np.any(near_pi):
        symmetric = (R + np.swapaxes(R, -1, -2)) / 2.0 - cos_angle[..., None, None] * np.eye(3)
        # Column with the largest diagonal entry is the best-conditioned multiple of the axis.
        column = np.argmax(np.diagonal(symmetric, axis1=-2, axis2=-1), axis=-1)
        axis = np.take_along_axis(symmetric, column[..., None, None], axis=-1)[..., 0]
        axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
        # Sign: agree with the (small) antisymmetric part where it is informative.
        sign = np.where(np.sum(axis * antisymmetric, axis=-1) < 0, -1.0, 1.0)
        result = np.where(near_pi[..., None], (sign * angle)[..., None] * axis, result)
    return result


def rotation_matrix(rotation_vector: Array) -> Array:
    """(3, 3) exp([r]×) for one (3,) rotation vector: the scalar fast path of :func:`exp_so3`."""
    x, y, z = float(rotation_vector[0]), float(rotation_vector[1]), float(rotation_vector[2])
    square = x * x + y * y + z * z
    if square < _SMALL_ANGLE * _SMALL_ANGLE:
        first, second = 1.0 - square / 6.0, 0.5 - square / 24.0
    else:
        angle = math.sqrt(square)
        first, second = math.sin(angle) / angle, (1.0 - math.cos(angle)) / square
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    # I + first [r]× + second [r]×², with [r]×² = r rᵀ − ‖r‖² I.
    return np.array(
        [
            [1.0 - second * (yy + zz), second * xy - first * z, second * xz + first * y],
            [second * xy + first * z, 1.0 - second * (xx + zz), second * yz - first * x],
            [second * xz - first * y, second * yz + first * x, 1.0 - second * (xx + yy)],
        ]
    )


def rotation_vector(rotation: Array) -> Array:
    """(3,) log of one (3, 3) rotation: the scalar fast path of :func:`log_so3`."""
    R = rotation
    wx, wy, wz = float(R[2, 1] - R[1, 2]), float(R[0, 2] - R[2, 0]), float(R[1, 0] - R[0, 1])
    cos_angle = max(-1.0, min(1.0, (float(R[0, 0] + R[1, 1] + R[2, 2]) - 1.0) / 2.0))
    sin_angle = 0.5 * math.sqrt(wx * wx + wy * wy + wz * wz)
    angle = math.atan2(sin_angle, cos_angle)
    if angle < _SMALL_ANGLE:
        scale = 0.5 + angle * angle / 12.0
        return np.array([scale * wx, scale * wy, scale * wz])
    if angle <= math.pi - 1e-4:
        scale = angle / (2.0 * sin_angle)
        return np.array([scale * wx, scale * wy, scale * wz])
    return log_so3(R)


def cross_matrix(vector: Array) -> Array:
    """(3, 3) [v]× of one (3,) vector: the scalar fast path of :func:`skew`."""
    x, y, z = float(vector[0]), float(vector[1]), float(vector[2])
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
