"""Small batched vector helpers.

numpy's general routines (``np.cross``, ``np.einsum`` with three operands) cost tens of
microseconds on the (N, 3) arrays of the control loop; these component-wise forms cost a
few, which is what keeps one control step within its budget.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


_NEXT = np.array([1, 2, 0])
_PREVIOUS = np.array([2, 0, 1])


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross product of (..., 3) arrays (broadcasting like ``np.cross``).

    (a × b)ⱼ = a_{j+1} b_{j+2} − a_{j+2} b_{j+1}, indices mod 3.
    """
    return a[..., _NEXT] * b[..., _PREVIOUS] - a[..., _PREVIOUS] * b[..., _NEXT]


def dot(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise dot product of (..., 3) arrays."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def norm(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise Euclidean norm of (..., 3) arrays."""
    return np.sqrt(dot(a, a))
