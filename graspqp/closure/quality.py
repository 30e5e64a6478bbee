"""Ferrari–Canny ε: the radius of the largest ball about the origin inside conv W.

The L1 grasp wrench space (unit total normal force) is the convex hull of the primitive
wrench columns of W. qhull (``scipy.spatial.ConvexHull``) returns its facets as unit
normals a and offsets b with aᵀw + b ≤ 0 inside, so the distance from the origin to each
facet's hyperplane is −b and

    ε = min over facets of (−b)        when the origin is inside (all −b > QUALITY_TOL).

Otherwise ε = 0 with status "not_force_closure"; when rank W < d (or qhull finds the
points flat) conv W has no interior and the status is "degenerate_hull". W is
dimensionless (torques over the characteristic length L), so ε is too.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError
from ..optim.tolerance import MARGIN_TOL
from .._validate import as_number
from .force_closure import as_wrench_stack
from .lp import RANK_RTOL, wrench_ranks
from .results import QUALITY_STATUSES, QualityBatch, QualityResult
from .settings import ClosureSettings
from .wrench import primitive_wrench_matrix, primitive_wrench_matrix_batch

__all__ = [
    "QUALITY_TOL",
    "ferrari_canny",
    "ferrari_canny_batch",
    "ferrari_canny_from_wrench",
    "ferrari_canny_from_wrenches",
]

QUALITY_TOL = MARGIN_TOL
"""The origin counts as inside conv W only if it is farther than this from every facet.

The same number as the LP's margin tolerance: near the boundary ε and t* are of the same
order (for the tilted two-finger grasps of the tests ε ≈ 0.9 t*), so the two verdicts
switch together; a grasp with ε below 1e-7 is numerically on the boundary anyway."""

_FAST_OPTIONS = "Q0"


def _convex_hull(points: NDArray[np.float64]) -> Any:
    """qhull without pre-merging first (3x faster here, same ε to 1e-13), then its defaults.

    The cone edges of one contact span a 2-D affine plane in wrench space, so many facets
    are nearly coplanar; merging them ("Qx", qhull's default from 5-D up) is what costs.
    Without it qhull may stop with a precision error; then the defaults are used.
    """
    from scipy.spatial import ConvexHull, QhullError  # lazy: `import graspqp` must not load qhull

    try:
        return ConvexHull(points, qhull_options=_FAST_OPTIONS)
    except QhullError:
        return ConvexHull(points)


def _hull_epsilon(points: NDArray[np.float64]) -> tuple[float, str, int, str]:
    from scipy.spatial import QhullError

    try:
        hull = _convex_hull(points)
    except QhullError as error:
        first_line = str(error).strip().splitlines()[0] if str(error).strip() else "QhullError"
        return 0.0, "degenerate_hull", 0, f"qhull: {first_line}"
    distance = float(-hull.equations[:, -1].max())
    facets = int(hull.equations.shape[0])
    if distance > QUALITY_TOL:
        return distance, "ok", facets, f"epsilon = {distance:.6g} over {facets} facets"
    return 0.0, "not_force_closure", facets, (
        f"origin outside or on conv W (nearest facet offset {distance:.3g})"
    )


def ferrari_canny_from_wrenches(wrenches: ArrayLike, *, rank_rtol: float = RANK_RTOL) -> QualityBatch:
    """ε for a (B, d, M) stack (or one (d, M)) of wrench matrices (M >= d + 1 for a hull)."""
    w = as_wrench_stack(wrenches)
    as_number(rank_rtol, "rank_rtol", low=1e-15, high=0.5)
    count, dimension, _ = w.shape
    rank = wrench_ranks(w, rank_rtol)
    epsilon = np.zeros(count)
    facets = np.zeros(count, dtype=np.int64)
    status: list[str] = []
    messages: list[str] = []
    for i in range(count):
        if rank[i] < dimension:
            status.append("degenerate_hull")
            messages.append(f"rank W = {int(rank[i])} < {dimension}: {QUALITY_STATUSES['degenerate_hull']}")
            continue
        eps, state, nfacets, message = _hull_epsilon(w[i].T)
        epsilon[i], facets[i] = eps, nfacets
        status.append(state)
        messages.append(message)
    return QualityBatch(
        epsilon=epsilon, status=tuple(status), rank=rank.astype(np.int64), facets=facets,
        messages=tuple(messages),
    )


def ferrari_canny_from_wrench(wrench: ArrayLike, *, rank_rtol: float = RANK_RTOL) -> QualityResult:
    """ε for one (d, M) wrench matrix (e.g. W = [I₆, −I₆]: ε = 1/√6)."""
    if np.ndim(wrench) != 2:
        raise InvalidInputError(f"wrench must have shape (d, M), got {np.shape(wrench)}", "wrench")
    return ferrari_canny_from_wrenches(wrench, rank_rtol=rank_rtol)[0]


def ferrari_canny_batch(
    points: ArrayLike,
    normals: ArrayLike,
    settings: ClosureSettings | None = None,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: ArrayLike | None = None,
    **overrides: Any,
) -> QualityBatch:
    """ε for B grasps: (B, k, 3) points and outward normals (arguments as :func:`ferrari_canny`)."""
    wrenches = primitive_wrench_matrix_batch(
        points, normals, settings, tangent1=tangent1, center=center, characteristic_length=characteristic_length,
        **overrides,
    )
    return ferrari_canny_from_wrenches(wrenches)


def ferrari_canny(
    points: ArrayLike,
    normals: ArrayLike,
    settings: ClosureSettings | None = None,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: float | None = None,
    **overrides: Any,
) -> QualityResult:
    """Ferrari–Canny ε of a grasp (L1 wrench space, torques over L about ``center``).

    Arguments as for :func:`graspqp.closure.force_closure` (``settings`` and its keyword
    overrides). ε depends on ``center`` (default: the contact centroid) and on L (default:
    max contact distance from the centroid; pass the object's radius,
    ``Surface.characteristic_length``, to compare grasps on one object). It does not change
    when object, contacts and L are scaled together.

    Returns:
        :class:`~graspqp.closure.results.QualityResult` (``epsilon``, ``status``, ...).
    """
    wrench = primitive_wrench_matrix(
        points, normals, settings, tangent1=tangent1, center=center, characteristic_length=characteristic_length,
        **overrides,
    )
    return ferrari_canny_from_wrenches(wrench)[0]
