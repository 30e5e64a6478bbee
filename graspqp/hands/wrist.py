"""A floating wrist: the SE(3) part of a hand configuration, integrated on the manifold.

A configuration starts with the wrist position p (3) and rotation vector r of its rotation
R (3); the rest are joint coordinates that add. A step (v, ω, Δθ) is a world-frame
velocity of the wrist origin, a world-frame angular velocity and joint changes:

    p ← p + v,    R ← exp([ω]×) R,    θ ← θ + Δθ.

A point w fixed in a hand body, at w_h in the hand frame (w = p + R w_h), moves by

    ∂w/∂(v, ω, Δθ) = [I, −[w − p]×, R J_h(w_h)],

J_h the point's Jacobian in the hand frame with respect to θ.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..geometry.rotation import cross_matrix, exp_so3, log_so3, rotation_matrix, rotation_vector

__all__ = ["WRIST_DOF", "wrist_difference", "wrist_integrate", "wrist_point_jacobian"]

Array = NDArray[np.float64]

#: Length of the wrist part of a configuration and of a step.
WRIST_DOF = 6


def wrist_integrate(q: Array, dq: Array) -> Array:
    """integrate(q, Δq) for (n,) or (B, n) arrays (see the module docstring)."""
    if q.ndim == 1 and dq.ndim == 1:
        rotation = rotation_matrix(dq[3:6]) @ rotation_matrix(q[3:6])
        return np.concatenate([q[0:3] + dq[0:3], rotation_vector(rotation), q[6:] + dq[6:]])
    rotation = exp_so3(dq[..., 3:6]) @ exp_so3(q[..., 3:6])
    return np.concatenate([q[..., 0:3] + dq[..., 0:3], log_so3(rotation), q[..., 6:] + dq[..., 6:]], axis=-1)


def wrist_difference(q1: Array, q0: Array) -> Array:
    """The step Δq with wrist_integrate(q0, Δq) = q1."""
    relative = exp_so3(q1[..., 3:6]) @ np.swapaxes(exp_so3(q0[..., 3:6]), -1, -2)
    return np.concatenate([q1[..., 0:3] - q0[..., 0:3], log_so3(relative), q1[..., 6:] - q0[..., 6:]], axis=-1)


def wrist_point_jacobian(position: Array, rotation: Array, point: Array, local_jacobian: Array) -> Array:
    """(3, 6 + m) [I, −[w − p]×, R J_h] of a world point w with hand-frame Jacobian J_h (3, m)."""
    m = local_jacobian.shape[1]
    J = np.empty((3, WRIST_DOF + m))
    J[:, 0:3] = np.eye(3)
    J[:, 3:6] = -cross_matrix(point - position)
    J[:, 6:] = rotation @ local_jacobian
    return J
