"""Dense matrices as CSC with every entry stored, so that updates keep one pattern.

OSQP and Clarabel take sparse (CSC) matrices and update only their nonzero values; our
problems are dense and their zeros move from step to step (a collision row's gradient
component that happens to be 0). Storing every entry — zeros included — keeps the pattern
fixed for a given shape, so a solver set up once can be updated with ``values(M)``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

__all__ = ["DensePattern", "UpperPattern"]


class DensePattern:
    """The full (rows × cols) pattern in CSC order."""

    def __init__(self, rows: int, cols: int) -> None:
        self.shape = (rows, cols)
        self.indptr = np.arange(0, rows * cols + 1, rows, dtype=np.int64) if rows else np.zeros(cols + 1, np.int64)
        self.indices = np.tile(np.arange(rows, dtype=np.int64), cols)

    def values(self, matrix: NDArray[np.float64]) -> NDArray[np.float64]:
        """The CSC data array of ``matrix`` (column-major copy)."""
        return matrix.ravel(order="F")

    def csc(self, matrix: NDArray[np.float64]):  # -> scipy.sparse.csc_matrix
        from scipy import sparse

        return sparse.csc_matrix((self.values(matrix), self.indices, self.indptr), shape=self.shape)


class UpperPattern:
    """The upper triangle (diagonal included) of an (n × n) matrix in CSC order."""

    def __init__(self, n: int) -> None:
        self.shape = (n, n)
        rows, cols = _upper_indices(n)
        self.rows, self.cols = rows, cols
        self.indices = rows.astype(np.int64)
        self.indptr = np.concatenate([[0], np.cumsum(np.arange(1, n + 1))]).astype(np.int64)

    def values(self, matrix: NDArray[np.float64]) -> NDArray[np.float64]:
        """The CSC data array of the upper triangle of ``matrix``."""
        return matrix[self.rows, self.cols]

    def csc(self, matrix: NDArray[np.float64]):  # -> scipy.sparse.csc_matrix
        from scipy import sparse

        return sparse.csc_matrix((self.values(matrix), self.indices, self.indptr), shape=self.shape)


@lru_cache(maxsize=64)
def _upper_indices(n: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    # Column j holds rows 0..j: column-major order of the upper triangle.
    cols, rows = np.tril_indices(n)  # row-major lower, transposed == column-major upper
    rows.flags.writeable = False
    cols.flags.writeable = False
    return rows, cols
