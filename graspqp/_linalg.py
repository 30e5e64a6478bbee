"""Small batched vector helpers.

numpy's general routines (``np.cross``, ``np.einsum`` with three operands) cost tens of
microseconds on the (N, 3) arrays of the control loop; these component-wise forms cost a
few, which is what keeps one control step within its budget.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross product of (..., 3) arrays (broadcasting like ``np.cross``)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def dot(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise dot product of (..., 3) arrays."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def norm(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise Euclidean norm of (..., 3) arrays."""
    return np.sqrt(dot(a, a))
