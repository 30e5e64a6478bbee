"""Gathering a box's collision rows near a mesh into arrays: a compiled kernel and its numpy twin.

For the c candidate pieces of one box, the rows of piece j (in order) are its closest pair
(if it was found within the detection distance, ``kept[j]``, and is below the rows'
threshold ``near`` ≤ the detection distance, :mod:`graspqp.limits.row_pruning`), then each
corner k whose face-plane value is below ``near``, except the pair's own witness point
(|corner − witness|² < 1e-18: the same row twice); pieces not kept give no rows. Each row carries the code 9 j + slot
(slot 0 the pair, 1 + k corner k), from which the caller makes its label.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["gather_rows_kernel", "gather_rows_numpy"]

Array = NDArray[np.float64]


def gather_rows_kernel(corners: Array, values: Array, normals: Array, pair_distance: Array, pair_point: Array,
                       pair_normal: Array, kept: NDArray[np.bool_], near: float, out_distance: Array,
                       out_point: Array, out_normal: Array, out_code: NDArray[np.int64]) -> int:
    """Fill the first m entries of the out arrays (each sized 9 c) with the rows; return m."""
    m = 0
    for j in range(values.shape[0]):
        if not kept[j]:
            continue
        if pair_distance[j] < near:
            out_distance[m] = pair_distance[j]
            for a in range(3):
                out_point[m, a] = pair_point[j, a]
                out_normal[m, a] = pair_normal[j, a]
            out_code[m] = 9 * j
            m += 1
        for k in range(corners.shape[0]):
            if not values[j, k] < near:
                continue
            d0 = corners[k, 0] - pair_point[j, 0]
            d1 = corners[k, 1] - pair_point[j, 1]
            d2 = corners[k, 2] - pair_point[j, 2]
            if d0 * d0 + d1 * d1 + d2 * d2 < 1e-18:
                continue
            out_distance[m] = values[j, k]
            for a in range(3):
                out_point[m, a] = corners[k, a]
                out_normal[m, a] = normals[j, k, a]
            out_code[m] = 9 * j + 1 + k
            m += 1
    return m


def gather_rows_numpy(corners: Array, values: Array, normals: Array, pair_distance: Array, pair_point: Array,
                      pair_normal: Array, kept: NDArray[np.bool_], near: float) -> tuple[Array, Array, Array, Array]:
    """The twin of :func:`gather_rows_kernel`: (distances, points, normals, codes) of the rows."""
    count = values.shape[0]
    offsets = corners[None, :, :] - pair_point[:, None, :]
    close = (values < near) & (np.einsum("jki,jki->jk", offsets, offsets) >= 1e-18) & kept[:, None]
    # (c, 9): slot 0 the pair, 1..8 the corners
    table = np.concatenate([(kept & (pair_distance < near))[:, None], close], axis=1)
    codes = np.flatnonzero(table)
    distance = np.concatenate([pair_distance[:, None], values], axis=1).reshape(-1)[codes]
    point = np.concatenate([pair_point[:, None, :], np.broadcast_to(corners, (count,) + corners.shape)], axis=1)
    normal = np.concatenate([pair_normal[:, None, :], normals], axis=1)
    return distance, point.reshape(-1, 3)[codes], normal.reshape(-1, 3)[codes], codes
