"""The force-closure test: rank W = 6 and t* > 0 (see :mod:`graspqp.closure.lp`).

One call handles a whole batch: W, its rank and the feasibility of the equalities are
computed for every grasp at once with numpy; only the LPs run one by one, through the
solver chain (:class:`graspqp.solvers.LPSolver`: backends that keep their workspaces
between calls), whose answers are re-checked together (:mod:`graspqp.optim.kkt`). An
answer that fails the re-check produces no verdict: its grasp goes to the next backend of
the LP fallback order, and if every backend fails, :class:`~graspqp.errors.NoSolutionFound`
is raised with the LP and every backend's attempt.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_float_array, as_number
from ..errors import InvalidInputError, NoSolutionFound
from ..optim.solution import RESIDUAL_NAMES, Attempt, LPSolution
from ..optim.tolerance import DEFAULT_LP_TOLERANCE, MARGIN_TOL, RECHECK_TOL, LPTolerance
from ..solvers.chain import LPSolver
from .lp import RANK_RTOL, closure_lp_unchecked, equilibrium_feasible_given_rank, reduce_rows, wrench_ranks
from .results import ForceClosureBatch, ForceClosureResult
from .settings import ClosureSettings
from .wrench import primitive_wrench_matrix, primitive_wrench_matrix_batch

__all__ = [
    "MARGIN_TOL",
    "force_closure",
    "force_closure_batch",
    "force_closure_from_wrench",
    "force_closure_from_wrenches",
    "as_wrench_stack",
]


def as_wrench_stack(wrenches: ArrayLike, name: str = "wrench") -> NDArray[np.float64]:
    """Validate a (d, M) matrix or a (B, d, M) stack of wrench matrices; return (B, d, M)."""
    w = as_float_array(wrenches, name)
    if w.ndim == 2:
        w = w[None]
    if w.ndim != 3 or w.shape[1] < 2 or w.shape[2] < 1:  # d >= 2: qhull has no 1-D hull
        raise InvalidInputError(f"{name} must have shape (d, M) or (B, d, M) with d >= 2, got {w.shape}", name)
    if not np.all(np.isfinite(w)):
        raise InvalidInputError(f"{name} contains NaN or inf", name)
    return w


def _describe(attempt: Attempt) -> str:
    """'backend: status[: error][; re-check: residuals]' for the NoSolutionFound message."""
    text = f"{attempt.backend}: {attempt.status}"
    if attempt.error:
        text += f": {attempt.error}"
    if attempt.check is not None and attempt.reason:
        text += f"; {attempt.reason}"
    return text


def force_closure_from_wrenches(
    wrenches: ArrayLike,
    *,
    backend: str | None = None,
    fallback: bool = True,
    margin_tol: float = MARGIN_TOL,
    rank_rtol: float = RANK_RTOL,
) -> ForceClosureBatch:
    """Force-closure verdicts for a (B, d, M) stack (or one (d, M)) of wrench matrices.

    Full rank means rank d (6 for spatial grasps). ``backend`` names the first LP backend
    to try (default: :func:`graspqp.solvers.default_closure_backend`); with ``fallback``
    the other installed ones follow in the LP fallback order.

    Raises:
        InvalidInputError: bad shape or NaN/inf.
        UnknownNameError: unknown backend.
        SolverNotAvailable: the named backend is not installed.
        NoSolutionFound: no backend produced an answer that passed the re-check.
    """
    w = as_wrench_stack(wrenches)
    as_number(rank_rtol, "rank_rtol", low=1e-15, high=0.5)
    as_number(margin_tol, "margin_tol", low=0.0, high=1.0)
    tolerance = DEFAULT_LP_TOLERANCE if margin_tol == MARGIN_TOL else LPTolerance(margin=margin_tol)
    solver = LPSolver.make(backend, fallback=fallback, tolerance=tolerance)
    count, dimension, _ = w.shape
    rank = wrench_ranks(w, rank_rtol)
    feasible = equilibrium_feasible_given_rank(w, rank, rank_rtol)
    margin = np.full(count, -np.inf)
    residuals = np.full((count, len(RESIDUAL_NAMES)), np.nan)
    solved_by: list[str | None] = [None] * count
    pending = np.nonzero(feasible)[0]
    if pending.size:
        solutions = _solve_lps(solver, w, rank, pending, rank_rtol)
        margin[pending] = [solution.check.margin for solution in solutions]
        residuals[pending] = [solution.check.row for solution in solutions]
        for i, solution in zip(pending.tolist(), solutions):
            solved_by[i] = solution.backend

    full_rank = rank == dimension
    is_closure = full_rank & feasible & (margin > margin_tol)
    status = np.where(
        ~full_rank,
        "rank_deficient",
        np.where(~feasible, "lp_infeasible", np.where(is_closure, "force_closure", "margin_not_positive")),
    )
    return ForceClosureBatch(
        is_force_closure=is_closure,
        margin=margin,
        rank=rank.astype(np.int64),
        solver=tuple(solved_by),
        residuals=residuals,
        status=tuple(status.tolist()),
    )


def _solve_lps(
    solver: LPSolver, w: NDArray[np.float64], rank: NDArray[np.int64], pending: NDArray[np.intp], rank_rtol: float
) -> list[LPSolution]:
    """The re-checked LP solution of each grasp in ``pending`` (NoSolutionFound for the first unsolved)."""
    count, dimension, _ = w.shape
    lps = []
    for i in pending:
        wrench = w[i]
        if rank[i] < dimension:  # redundant equality rows would trouble active-set and interior-point solvers
            reduced = reduce_rows(wrench, rank_rtol)
            wrench = np.zeros_like(wrench)
            wrench[: reduced.shape[0]] = reduced
        lps.append(closure_lp_unchecked(wrench[: rank[i]], dimension))
    outcome = solver.solve_batch(lps)
    unsolved = outcome.unsolved
    if unsolved:
        first, tried = int(pending[unsolved[0]]), outcome.attempts[unsolved[0]]
        raise NoSolutionFound(
            f"no closure LP backend ({', '.join(solver.names)}) gave an answer passing the re-check "
            f"(tolerance {RECHECK_TOL:g}) for {len(unsolved)} of {count} grasps, first grasp "
            f"{first}: {'; '.join(_describe(attempt) for attempt in tried)}. Try another backend= or "
            "check the grasp for near-degenerate contacts.",
            problem=lps[unsolved[0]],
            results=tried,
        )
    return outcome.solutions  # type: ignore[return-value]  # none is None: every LP was solved


def force_closure_from_wrench(
    wrench: ArrayLike,
    *,
    backend: str | None = None,
    fallback: bool = True,
    margin_tol: float = MARGIN_TOL,
    rank_rtol: float = RANK_RTOL,
) -> ForceClosureResult:
    """Force-closure verdict for one (d, M) wrench matrix (e.g. W = [I₆, −I₆]: t* = 1/12)."""
    if np.ndim(wrench) != 2:
        raise InvalidInputError(f"wrench must have shape (d, M), got {np.shape(wrench)}", "wrench")
    return force_closure_from_wrenches(
        wrench, backend=backend, fallback=fallback, margin_tol=margin_tol, rank_rtol=rank_rtol
    )[0]


def force_closure_batch(
    points: ArrayLike,
    normals: ArrayLike,
    settings: ClosureSettings | None = None,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: ArrayLike | None = None,
    backend: str | None = None,
    fallback: bool = True,
    **overrides: Any,
) -> ForceClosureBatch:
    """Force-closure verdicts for B grasps of k contacts: (B, k, 3) points and outward normals.

    Arguments as for :func:`force_closure`, with a leading batch axis on the arrays
    (``center`` (3,) or (B, 3), ``characteristic_length`` a number or (B,)).
    """
    wrenches = primitive_wrench_matrix_batch(
        points, normals, settings, tangent1=tangent1, center=center, characteristic_length=characteristic_length,
        **overrides,
    )
    return force_closure_from_wrenches(wrenches, backend=backend, fallback=fallback)


def force_closure(
    points: ArrayLike,
    normals: ArrayLike,
    settings: ClosureSettings | None = None,
    *,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: float | None = None,
    backend: str | None = None,
    fallback: bool = True,
    **overrides: Any,
) -> ForceClosureResult:
    """Is the grasp force closure? rank W = 6 and max t s.t. W λ = 0, 1ᵀλ = 1, λ ≥ t has t* > 0.

    Args:
        points: (k, 3) contact points in metres, k >= 2.
        normals: (k, 3) **outward** surface normals (contact forces push along −n̂).
        settings: the friction model (default ``ClosureSettings()``: soft contacts,
            μ = 0.5, 8 edges; :class:`~graspqp.closure.settings.ClosureSettings` says why).
        tangent1: optional (k, 3) first tangents (default: ``tangent_frame``).
        center: torque reference (default: contact centroid; the verdict does not depend on it).
        characteristic_length: L in metres (default: max contact distance from the centroid).
        backend: first LP backend to try (default: the fastest installed, see
            ``default_closure_backend()``); fallback: try the others if it fails.
        **overrides: ``mu``, ``contact``, ``torsion``, ``edges``, ``phase`` — replace that
            field of ``settings`` (``force_closure(p, n, contact="hard", mu=0.3)``).

    Returns:
        :class:`~graspqp.closure.results.ForceClosureResult` (``is_force_closure``,
        ``margin`` = t*, ``rank``, ``solver``, ``residuals``, ``status``).

    Raises:
        InvalidInputError, UnknownNameError, SolverNotAvailable, NoSolutionFound; TypeError
        for a keyword that is not a closure setting.
    """
    wrench = primitive_wrench_matrix(
        points, normals, settings, tangent1=tangent1, center=center, characteristic_length=characteristic_length,
        **overrides,
    )
    return force_closure_from_wrenches(wrench, backend=backend, fallback=fallback)[0]
