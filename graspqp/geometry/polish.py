"""Exact distance between a box (a hand body) and a convex analytic solid, by projected Newton.

FCL's GJK stops early on curved shapes (measured on box/sphere pairs: distance errors up
to 1e-4 m and witness normals off by up to 0.03 rad), and alternating projections
converge slowly exactly where it matters (a box face a few millimetres from a curved
side contracts by R/(R + d) per iteration). So the distance between a box B and a solid
O outside it is polished by projected Newton on

    f(y) = d_O(t + R y),   y ∈ [−e/2, e/2]   (box-local coordinates),

a convex function of y with gradient Rᵀ n̂ and Hessian Rᵀ H R, where n̂ and H are the
solid's outward normal and distance-field Hessian at x = t + R y
(:mod:`graspqp.geometry.solids`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .solids import ZERO_MATRIX, Mat, Solid

__all__ = ["polish_box_distance"]

Array = NDArray[np.float64]


def _solve3(H: list[float], g: list[float]) -> list[float]:
    """x with H x = g for a row-major 3 x 3 H (Gaussian elimination, partial pivoting)."""
    rows = [[H[0], H[1], H[2], g[0]], [H[3], H[4], H[5], g[1]], [H[6], H[7], H[8], g[2]]]
    for column in range(3):
        pivot = max(range(column, 3), key=lambda r: abs(rows[r][column]))
        rows[column], rows[pivot] = rows[pivot], rows[column]
        top = rows[column]
        for r in range(column + 1, 3):
            factor = rows[r][column] / top[column]
            if factor:
                row = rows[r]
                for c in range(column, 4):
                    row[c] -= factor * top[c]
    x = [0.0, 0.0, 0.0]
    for r in (2, 1, 0):
        row = rows[r]
        x[r] = (row[3] - sum(row[c] * x[c] for c in range(r + 1, 3))) / row[r]
    return x


def _rotate_hessian(w: Mat, r00: float, r01: float, r02: float, r10: float, r11: float, r12: float,
                    r20: float, r21: float, r22: float) -> list[float]:
    """Rᵀ W R, row-major, for a row-major W and R given by its entries."""
    a = (w[0] * r00 + w[1] * r10 + w[2] * r20, w[0] * r01 + w[1] * r11 + w[2] * r21,
         w[0] * r02 + w[1] * r12 + w[2] * r22,
         w[3] * r00 + w[4] * r10 + w[5] * r20, w[3] * r01 + w[4] * r11 + w[5] * r21,
         w[3] * r02 + w[4] * r12 + w[5] * r22,
         w[6] * r00 + w[7] * r10 + w[8] * r20, w[6] * r01 + w[7] * r11 + w[8] * r21,
         w[6] * r02 + w[7] * r12 + w[8] * r22)  # W R
    return [r00 * a[0] + r10 * a[3] + r20 * a[6], r00 * a[1] + r10 * a[4] + r20 * a[7],
            r00 * a[2] + r10 * a[5] + r20 * a[8],
            r01 * a[0] + r11 * a[3] + r21 * a[6], r01 * a[1] + r11 * a[4] + r21 * a[7],
            r01 * a[2] + r11 * a[5] + r21 * a[8],
            r02 * a[0] + r12 * a[3] + r22 * a[6], r02 * a[1] + r12 * a[4] + r22 * a[7],
            r02 * a[2] + r12 * a[5] + r22 * a[8]]


def _newton_step(H: list[float], gradient: list[float], index: list[int], d: float) -> list[float]:
    """The Newton step −H_ff⁻¹ g_f on the free coordinates f = ``index`` (1, 2 or 3 of them).

    Flat directions (a face over a face) have zero curvature and zero gradient: a small
    ridge 1e-9/d only keeps the solve defined there. ``H`` (row-major) may be modified.
    """
    ridge = 1e-9 / max(d, 1e-9)
    step = [0.0, 0.0, 0.0]
    count = len(index)
    if count == 3:
        H[0] += ridge
        H[4] += ridge
        H[8] += ridge
        return [-v for v in _solve3(H, gradient)]
    if count == 1:
        i = index[0]
        step[i] = -gradient[i] / (H[4 * i] + ridge)
        return step
    i, j = index
    a_, b_, c_ = H[4 * i] + ridge, H[3 * i + j], H[4 * j] + ridge
    det = a_ * c_ - b_ * b_
    step[i] = -(c_ * gradient[i] - b_ * gradient[j]) / det
    step[j] = -(a_ * gradient[j] - b_ * gradient[i]) / det
    return step


def polish_box_distance(
    solid: Solid,
    rotation: Array,
    translation: Array,
    half: Array,
    start: Array,
    tolerance: float = 1e-12,
    iterations: int = 30,
) -> tuple[float, Array, Array] | None:
    """(d, body point, object point) of a box clear of a convex object, by projected Newton.

    Runs on Python floats (the solid's :meth:`~graspqp.geometry.solids.Solid.closest_point`
    and :meth:`~graspqp.geometry.solids.Solid.hessian_at`): a few dozen flops per
    iteration, where numpy's per-call overhead on 3-vectors cost ~30 µs. One function of
    ~80 lines: the projected iteration and its backtracking share the loop's float state
    (y, x, p, gap, d), which helper calls would have to pack and unpack.

    Args:
        solid: the convex object.
        rotation, translation: the box pose; half: its half side lengths.
        start: (3,) a world point of the box near the closest one (FCL's witness).

    Returns:
        the exact pair, or None if the iteration met the object (the box touches or
        penetrates it: the caller keeps FCL's signed answer).
    """
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
    t0, t1, t2 = translation.tolist()
    hi = half.tolist()
    lo = [-v for v in hi]
    h0, h1, h2 = hi
    s0, s1, s2 = (start - translation).tolist()
    closest, hessian = solid.closest_point, solid.hessian_at
    y = [min(max(r00 * s0 + r10 * s1 + r20 * s2, -h0), h0), min(max(r01 * s0 + r11 * s1 + r21 * s2, -h1), h1),
         min(max(r02 * s0 + r12 * s1 + r22 * s2, -h2), h2)]
    x = (t0 + r00 * y[0] + r01 * y[1] + r02 * y[2],
         t1 + r10 * y[0] + r11 * y[1] + r12 * y[2],
         t2 + r20 * y[0] + r21 * y[1] + r22 * y[2])
    p = closest(x)
    gap = (x[0] - p[0], x[1] - p[1], x[2] - p[2])
    d = math.sqrt(gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2])
    for _ in range(iterations):
        if d <= 1e-12:
            return None
        n = (gap[0] / d, gap[1] / d, gap[2] / d)
        gradient = [r00 * n[0] + r10 * n[1] + r20 * n[2],
                    r01 * n[0] + r11 * n[1] + r21 * n[2],
                    r02 * n[0] + r12 * n[1] + r22 * n[2]]
        # Coordinates held at a bound by a gradient pushing outwards are fixed.
        index = [
            i for i in range(3)
            if not ((y[i] <= lo[i] + 1e-15 and gradient[i] > 0.0) or (y[i] >= hi[i] - 1e-15 and gradient[i] < 0.0))
        ]
        if not index:
            break
        # H = Rᵀ H_world R (zero over a flat face or inside a curved one: nothing to rotate).
        w = hessian(x, p, d, n)
        if w is ZERO_MATRIX:
            H = [0.0] * 9
        else:
            H = _rotate_hessian(w, r00, r01, r02, r10, r11, r12, r20, r21, r22)
        step = _newton_step(H, gradient, index, d)
        # Backtracking on the projected step: f is convex, so this terminates.
        scale = 1.0
        for _ in range(40):
            y0 = min(max(y[0] + scale * step[0], -h0), h0)
            y1 = min(max(y[1] + scale * step[1], -h1), h1)
            y2 = min(max(y[2] + scale * step[2], -h2), h2)
            y_new = [y0, y1, y2]
            x_new = (t0 + r00 * y0 + r01 * y1 + r02 * y2,
                     t1 + r10 * y0 + r11 * y1 + r12 * y2,
                     t2 + r20 * y0 + r21 * y1 + r22 * y2)
            p_new = closest(x_new)
            gap_new = (x_new[0] - p_new[0], x_new[1] - p_new[1], x_new[2] - p_new[2])
            d_new = math.sqrt(gap_new[0] * gap_new[0] + gap_new[1] * gap_new[1] + gap_new[2] * gap_new[2])
            if d_new <= d + 1e-15:
                break
            scale *= 0.5
        else:
            break
        moved = max(abs(y_new[0] - y[0]), abs(y_new[1] - y[1]), abs(y_new[2] - y[2]))
        y, x, p, gap, d = y_new, x_new, p_new, gap_new, d_new
        if moved <= tolerance:
            break
    if d <= 1e-12:
        return None
    return d, np.array(x), np.array(p)
