"""The force-closure test: rank W = 6 and t* > 0 (see :mod:`graspqp.closure.lp`).

One call handles a whole batch: W, its rank and the feasibility of the equalities are
computed for every grasp at once with numpy; only the LPs run one by one, each through a
backend that keeps its workspace between calls; the answers are then re-checked together
(:mod:`graspqp.closure.recheck`). An answer that fails the re-check produces no verdict:
its grasp goes to the next backend of :func:`graspqp.closure.backends.backend_order`, and
if every backend fails, :class:`~graspqp.errors.NoSolutionFound` is raised with the LP and
every backend's answer.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, NoSolutionFound
from .backends import LPAnswer, backend_order, get_backend
from .contacts import DEFAULT_EDGES, ContactModel
from .lp import RANK_RTOL, build_closure_lp, closure_lp_unchecked, equilibrium_feasible_given_rank, reduce_rows, wrench_ranks
from .recheck import RECHECK_TOL, RESIDUAL_NAMES, LPResiduals, recheck_answers
from .recheck import accepted as answers_accepted
from .results import ForceClosureBatch, ForceClosureResult
from .wrench import primitive_wrench_matrix, primitive_wrench_matrix_batch

__all__ = [
    "MARGIN_TOL",
    "force_closure",
    "force_closure_batch",
    "force_closure_from_wrench",
    "force_closure_from_wrenches",
    "as_wrench_stack",
]

MARGIN_TOL = 1e-7
"""A grasp is force closure only if t* > MARGIN_TOL (t* is at most 1/M, e.g. 1/24)."""


def as_wrench_stack(wrenches: ArrayLike, name: str = "wrench") -> NDArray[np.float64]:
    """Validate a (d, M) matrix or a (B, d, M) stack of wrench matrices; return (B, d, M)."""
    try:
        w = np.asarray(wrenches, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"{name} must be numeric: {error}", name) from None
    if w.ndim == 2:
        w = w[None]
    if w.ndim != 3 or w.shape[1] < 1 or w.shape[2] < 1:
        raise InvalidInputError(f"{name} must have shape (d, M) or (B, d, M), got {w.shape}", name)
    if not np.all(np.isfinite(w)):
        raise InvalidInputError(f"{name} contains NaN or inf", name)
    return w


def _describe(answer: LPAnswer, residuals: NDArray[np.float64]) -> str:
    parts = ", ".join(f"{name} {value:.2g}" for name, value in zip(RESIDUAL_NAMES, residuals))
    return f"{answer.backend}: {answer.status}; re-check: {parts}"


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
    to try (default: :func:`graspqp.closure.backends.default_closure_backend`); with
    ``fallback`` the other installed ones follow in the documented order.

    Raises:
        InvalidInputError: bad shape or NaN/inf.
        UnknownNameError: unknown backend.
        SolverNotAvailable: the named backend is not installed.
        NoSolutionFound: no backend produced an answer that passed the re-check.
    """
    w = as_wrench_stack(wrenches)
    order = backend_order(backend, fallback)
    count, dimension, columns = w.shape
    rank = wrench_ranks(w, rank_rtol)
    feasible = equilibrium_feasible_given_rank(w, rank, rank_rtol)

    margin = np.full(count, -np.inf)
    residuals = np.full((count, len(RESIDUAL_NAMES)), np.nan)
    solver: list[str | None] = [None] * count

    lp_wrench = w.copy()
    for i in np.nonzero(feasible & (rank < dimension))[0]:
        reduced = reduce_rows(w[i], rank_rtol)
        lp_wrench[i] = 0.0
        lp_wrench[i, : reduced.shape[0]] = reduced

    pending = np.nonzero(feasible)[0]
    rejected: dict[int, list[tuple[LPAnswer, NDArray[np.float64]]]] = {}
    for name in order:
        if pending.size == 0:
            break
        solver_backend = get_backend(name)
        x = np.full((pending.size, columns + 1), np.nan)
        duals = np.full((pending.size, columns), np.nan)
        claimed = np.zeros(pending.size, dtype=bool)
        answers: list[LPAnswer] = []
        for j, i in enumerate(pending):
            lp = closure_lp_unchecked(lp_wrench[i, : rank[i]])
            try:
                answer = solver_backend.solve(lp)
            except Exception as error:  # a solver crash is one more rejected answer
                answer = solver_backend.failed(f"error: {type(error).__name__}: {error}")
            answers.append(answer)
            if answer.x is not None and answer.x.shape == (columns + 1,):
                x[j] = answer.x
            if answer.bound_duals is not None and answer.bound_duals.shape == (columns,):
                duals[j] = answer.bound_duals
            claimed[j] = answer.optimal
        certified, rows = recheck_answers(lp_wrench[pending], x, duals)
        accepted = claimed & answers_accepted(certified, rows, margin_tol)
        done = pending[accepted]
        margin[done] = certified[accepted]
        residuals[done] = rows[accepted]
        for i in done:
            solver[i] = name
        for j in np.nonzero(~accepted)[0]:
            rejected.setdefault(int(pending[j]), []).append((answers[j], rows[j]))
        pending = pending[~accepted]

    if pending.size:
        first = int(pending[0])
        tried = rejected.get(first, [])
        lines = "; ".join(_describe(answer, row) for answer, row in tried)
        raise NoSolutionFound(
            f"no closure LP backend ({', '.join(order)}) gave an answer passing the re-check "
            f"(tolerance {RECHECK_TOL:g}) for {pending.size} of {count} grasps, first grasp "
            f"{first}: {lines}. Try another backend= or check the grasp for near-degenerate "
            "contacts.",
            problem=build_closure_lp(lp_wrench[first, : rank[first]]),
            results=[
                {"backend": answer.backend, "status": answer.status, "answer": answer,
                 "residuals": LPResiduals.from_row(row)}
                for answer, row in tried
            ],
        )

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
        solver=tuple(solver),
        residuals=residuals,
        status=tuple(status.tolist()),
    )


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
    *,
    mu: float = 0.5,
    contact: str | ContactModel = "hard",
    torsion: float | None = None,
    edges: int = DEFAULT_EDGES,
    phase: float = 0.0,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: ArrayLike | None = None,
    backend: str | None = None,
    fallback: bool = True,
) -> ForceClosureBatch:
    """Force-closure verdicts for B grasps of k contacts: (B, k, 3) points and outward normals.

    Arguments as for :func:`force_closure`, with a leading batch axis on the arrays
    (``center`` (3,) or (B, 3), ``characteristic_length`` a number or (B,)).
    """
    wrenches = primitive_wrench_matrix_batch(
        points, normals, mu=mu, contact=contact, torsion=torsion, edges=edges, phase=phase, tangent1=tangent1, center=center,
        characteristic_length=characteristic_length,
    )
    return force_closure_from_wrenches(wrenches, backend=backend, fallback=fallback)


def force_closure(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    mu: float = 0.5,
    contact: str | ContactModel = "hard",
    torsion: float | None = None,
    edges: int = DEFAULT_EDGES,
    phase: float = 0.0,
    tangent1: ArrayLike | None = None,
    center: ArrayLike | None = None,
    characteristic_length: float | None = None,
    backend: str | None = None,
    fallback: bool = True,
) -> ForceClosureResult:
    """Is the grasp force closure? rank W = 6 and max t s.t. W λ = 0, 1ᵀλ = 1, λ ≥ t has t* > 0.

    Args:
        points: (k, 3) contact points in metres, k >= 2.
        normals: (k, 3) **outward** surface normals (contact forces push along −n̂).
        mu: Coulomb friction coefficient μ >= 0 (default 0.5).
        contact: "hard" (default: point contact with friction) or "soft" (adds torsional
            friction about n̂; needed for two-finger force closure, Lemma 1).
        torsion: soft-contact torsion γ in metres (|τ| <= γ f_n); default 0.1 μ L.
        edges: friction-cone edges m >= 3 (default 8); phase: first edge's angle from t₁.
        tangent1: optional (k, 3) first tangents (default: ``tangent_frame``).
        center: torque reference (default: contact centroid; the verdict does not depend on it).
        characteristic_length: L in metres (default: max contact distance from the centroid).
        backend: first LP backend to try (default: the fastest installed, see
            ``default_closure_backend()``); fallback: try the others if it fails.

    Returns:
        :class:`~graspqp.closure.results.ForceClosureResult` (``is_force_closure``,
        ``margin`` = t*, ``rank``, ``solver``, ``residuals``, ``status``).

    Raises:
        InvalidInputError, UnknownNameError, SolverNotAvailable, NoSolutionFound.
    """
    wrench = primitive_wrench_matrix(
        points, normals, mu=mu, contact=contact, torsion=torsion, edges=edges, phase=phase, tangent1=tangent1, center=center,
        characteristic_length=characteristic_length,
    )
    return force_closure_from_wrenches(wrench, backend=backend, fallback=fallback)[0]
