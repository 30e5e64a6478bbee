"""The refinement loop: follow a control law until unit frictionless equilibrium.

One iteration, for every grasp of a batch at once::

    fingertip centres ──> Surface.query ──> residuals (f, m, Ĵ_f, Ĵ_m, K)
      ──> law: u̇ ──> desired displacement Δx* = h · L · u̇ (capped per contact)
      ──> stepper: new configuration (free contacts: x + Δx*, put back on the surface
          by the next query; a hand: the step QP of :mod:`graspqp.step`)

The stepper is the one seam between the laws and how contacts move: refinement of
free-floating contacts (the paper's Experiment 1) and of a hand under limits share the
loop, the stopping rule and the result type.

Defaults (the paper gives no step size or stopping rule; chosen so that every bundled
object converges without tuning, see ``benchmarks/paper_experiment1.py``):

* ``length_scale`` L = the surface's characteristic length (its largest radius about the
  centroid): moments enter the laws as m / L and steps as h · L, so a grasp of a scaled
  copy of an object follows the scaled trajectory.
* ``step`` h = 0.05: displacement per iteration h · L · u̇, each contact's move capped at
  ``max_move`` · L = 0.05 · L.
* ``tol`` = 1e-4: converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol.
* ``max_steps`` = 2000.
* ``closure`` = :class:`ClosureSettings` (μ = 0.5, soft contacts, 8 cone edges): every
  result carries its final grasp's force-closure verdict and Ferrari–Canny ε, computed at
  the physical contacts with torques about the object's centroid over its
  characteristic length. Pass ``closure=None`` to skip.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linalg import norm
from ._validate import as_positive, check_finite
from .closure.settings import ClosureSettings
from .errors import InvalidInputError
from .laws import Law, LawLike, get_law
from .residuals import Residuals, residuals_from_surface
from .surfaces.base import Surface

__all__ = [
    "ClosureSettings",
    "FreeContactStepper",
    "RefineResult",
    "Stepper",
    "evaluate_closure",
    "refine",
    "refine_batch",
    "run_refinement",
]

DEFAULT_STEP = 0.05
DEFAULT_MAX_MOVE = 0.05
DEFAULT_TOL = 1e-4
DEFAULT_MAX_STEPS = 2000
#: Initial contacts farther than this (times L) from the surface are refused as "off the surface".
MAX_INITIAL_OFFSET = 0.1


@dataclass
class RefineResult:
    """The outcome of refining one grasp.

    Attributes:
        converged: ‖f‖ ≤ tol and ‖m‖/L ≤ tol were reached within ``max_steps``.
        status: "converged", "max_steps", or a stepper's own ("solver_failed", "off_surface").
        points: (k, 3) final fingertip centres (on the surface the centres move on).
        contacts: (k, 3) final physical contact points on the object.
        normals: (k, 3) final outward normals.
        steps: iterations taken (the number of moves made).
        history: (steps + 1, 2) per iteration (‖f‖, ‖m‖/L), row 0 the initial grasp.
        trajectory: (steps + 1, k, 3) fingertip centres at every iteration.
        law: the law's repr.
        length_scale: L used for the moment error, metres.
        force: (3,) final f; moment: (3,) final m (metres).
        configuration: (steps + 1, n) the stepper's configuration (hand joints) per iteration.
        closure, quality: the final grasp's force-closure and ε results (filled by the
            caller's closure settings; None when not evaluated).
        details: stepper-specific records (binding limits, solver statistics).
    """

    converged: bool
    status: str
    points: NDArray[np.float64]
    contacts: NDArray[np.float64]
    normals: NDArray[np.float64]
    steps: int
    history: NDArray[np.float64]
    trajectory: NDArray[np.float64]
    law: str
    length_scale: float
    force: NDArray[np.float64]
    moment: NDArray[np.float64]
    configuration: NDArray[np.float64] | None = None
    closure: Any = None
    quality: Any = None
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def force_error(self) -> float:
        """Final ‖f‖."""
        return float(self.history[-1, 0])

    @property
    def moment_error(self) -> float:
        """Final ‖m‖ / L."""
        return float(self.history[-1, 1])


class Stepper(ABC):
    """How a configuration moves the contacts: the seam between law and mechanism.

    A configuration is a (n,) vector per grasp (a batch is (B, n)); the stepper says
    where its fingertip centres are and how it realizes a desired displacement.
    """

    contact_count: int

    @abstractmethod
    def initial_state(self, initial: NDArray[np.float64]) -> NDArray[np.float64]:
        """(B, n) configurations from the caller's ``initial`` argument."""

    @abstractmethod
    def fingertips(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """(B, k, 3) fingertip centres of (B, n) configurations."""

    @abstractmethod
    def advance(
        self,
        state: NDArray[np.float64],
        indices: NDArray[np.int64],
        residuals: Residuals,
        distance: NDArray[np.float64],
        desired: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """(b, n) next configurations of the b active grasps.

        Args:
            state: (b, n) current configurations of the active grasps.
            indices: (b,) their positions in the whole batch (for per-grasp state).
            residuals: residuals at the current fingertip centres (projected on the surface).
            distance: (b, k) signed distance of the fingertip centres from the surface.
            desired: (b, k, 3) the law's displacement Δx* for each contact (tangent).
        """

    def halted(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """(b,) which of these grasps the stepper could not move and has stopped (none by default)."""
        return np.zeros(indices.shape[0], dtype=bool)

    def halt_status(self, index: int) -> str:
        """The status a halted grasp ends with (e.g. "solver_failed")."""
        return "halted"

    def details(self, index: int) -> dict[str, Any]:
        """Stepper-specific records for grasp ``index`` (empty by default)."""
        return {}


class FreeContactStepper(Stepper):
    """Free-floating contacts (the paper's Experiment 1): q = the k contact positions.

    Each step moves every contact by Δx*; the next surface query puts it back on the
    surface (closest point), so no normal correction is needed.
    """

    def __init__(self, contact_count: int) -> None:
        self.contact_count = contact_count

    def initial_state(self, initial: NDArray[np.float64]) -> NDArray[np.float64]:
        return initial.reshape(initial.shape[0], -1).copy()

    def fingertips(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        return state.reshape(state.shape[0], self.contact_count, 3)

    def advance(self, state, indices, residuals, distance, desired):
        return residuals.points.reshape(state.shape) + desired.reshape(state.shape)


def _as_initial_points(initial: ArrayLike) -> NDArray[np.float64]:
    """(B, k, 3) from (k, 3) or (B, k, 3) input, with clear errors."""
    try:
        array = np.asarray(initial, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError("initial contacts must be a numeric (k, 3) or (B, k, 3) array", "initial") from None
    if array.ndim == 2:
        array = array[None]
    if array.ndim != 3 or array.shape[-1] != 3:
        raise InvalidInputError(f"initial contacts must have shape (k, 3) or (B, k, 3), got {array.shape}", "initial")
    if array.shape[1] < 2:
        raise InvalidInputError(f"a grasp needs at least two contacts, got {array.shape[1]}", "initial")
    check_finite(array, "initial")
    return array


def run_refinement(
    surface: Surface,
    stepper: Stepper,
    state: NDArray[np.float64],
    law: Law,
    *,
    step: float,
    max_move: float,
    tol: float,
    max_steps: int,
    length_scale: float,
) -> list[RefineResult]:
    """The loop shared by every stepper, for a (B, n) batch of configurations.

    Grasps that converge are frozen; so are grasps the stepper halts
    (:meth:`Stepper.halted`); the rest go on until ``max_steps``.
    """
    batch = state.shape[0]
    count = stepper.contact_count
    history = np.full((batch, max_steps + 1, 2), np.nan)
    trajectory = np.full((batch, max_steps + 1, count, 3), np.nan)
    configurations = np.full((batch, max_steps + 1, state.shape[1]), np.nan)
    steps_taken = np.full(batch, max_steps)
    converged = np.zeros(batch, dtype=bool)
    statuses = np.full(batch, "max_steps", dtype=object)
    final: dict[str, NDArray[np.float64]] = {
        name: np.zeros((batch, count, 3)) for name in ("points", "contacts", "normals")
    }
    final_force = np.zeros((batch, 3))
    final_moment = np.zeros((batch, 3))
    active = np.arange(batch)
    current = state.copy()
    hint: NDArray[np.int64] | None = None
    move_cap = max_move * length_scale
    for iteration in range(max_steps + 1):
        fingertips = stepper.fingertips(current)
        query = surface.query(fingertips.reshape(-1, 3), hint=hint)
        residuals = residuals_from_surface(query, active.size, length_scale)
        force_error = residuals.force_error
        moment_error = residuals.moment_error
        history[active, iteration, 0] = force_error
        history[active, iteration, 1] = moment_error
        trajectory[active, iteration] = residuals.points
        configurations[active, iteration] = current
        contacts = query.contact.reshape(active.size, count, 3)

        def finish(rows: NDArray[np.bool_]) -> None:
            """Freeze the grasps in ``rows`` (a mask over the active ones) at this iteration."""
            finished = active[rows]
            steps_taken[finished] = iteration
            final["points"][finished] = residuals.points[rows]
            final["contacts"][finished] = contacts[rows]
            final["normals"][finished] = residuals.normals[rows]
            final_force[finished] = residuals.force[rows]
            final_moment[finished] = residuals.moment[rows]

        done = (force_error <= tol) & (moment_error <= tol)
        finishing = done | (iteration == max_steps)
        if np.any(finishing):
            converged[active[done]] = True
            statuses[active[done]] = "converged"
            finish(finishing)
        keep = ~finishing
        if not np.any(keep):
            break
        desired = step * length_scale * law.displacement(residuals)
        # Cap each contact's move: the law is built from local measurements only.
        lengths = norm(desired)
        desired *= np.minimum(1.0, move_cap / np.maximum(lengths, 1e-300))[..., None]
        distance = query.distance.reshape(active.size, count)
        advanced = stepper.advance(current, active, residuals, distance, desired)
        # A stepper may stop a grasp it cannot move (e.g. no QP backend solved its step):
        # it ends here, where it is, with the stepper's status.
        halted = stepper.halted(active) & keep
        if np.any(halted):
            statuses[active[halted]] = [stepper.halt_status(int(index)) for index in active[halted]]
            finish(halted)
            keep &= ~halted
            if not np.any(keep):
                break
        active = active[keep]
        current = advanced[keep]
        hint = query.feature.reshape(-1, count)[keep].reshape(-1)
    results = []
    for index in range(batch):
        taken = int(steps_taken[index])
        results.append(
            RefineResult(
                converged=bool(converged[index]),
                status=str(statuses[index]),
                points=final["points"][index],
                contacts=final["contacts"][index],
                normals=final["normals"][index],
                steps=taken,
                history=history[index, : taken + 1],
                trajectory=trajectory[index, : taken + 1],
                law=repr(law),
                length_scale=length_scale,
                force=final_force[index],
                moment=final_moment[index],
                configuration=configurations[index, : taken + 1],
                details=stepper.details(index),
            )
        )
    return results


def evaluate_closure(surface: Surface, results: list[RefineResult], settings: ClosureSettings) -> None:
    """Fill ``closure`` and ``quality`` of each result in place, in one batched call each."""
    from .closure import ferrari_canny_batch, force_closure_batch

    points = np.stack([result.contacts for result in results])
    normals = np.stack([result.normals for result in results])
    where = dict(center=surface.centroid, characteristic_length=surface.characteristic_length)
    verdicts = force_closure_batch(points, normals, settings, **where)
    qualities = ferrari_canny_batch(points, normals, settings, **where)
    for index, result in enumerate(results):
        result.closure = verdicts[index]
        result.quality = qualities[index]


def check_near_surface(
    surface: Surface, fingertips: NDArray[np.float64], scale: float, what: str, advice: str, argument: str
) -> None:
    """Refuse (B, k, 3) starting fingertips farther than MAX_INITIAL_OFFSET · L from the surface.

    Raises:
        InvalidInputError: naming the first such fingertip, its distance, and ``advice``.
    """
    distance = surface.signed_distance(fingertips.reshape(-1, 3)).reshape(fingertips.shape[:2])
    far = np.abs(distance) > MAX_INITIAL_OFFSET * scale
    if np.any(far):
        grasp, contact = (int(i) for i in np.argwhere(far)[0])
        raise InvalidInputError(
            f"{what} {contact} of grasp {grasp} is {distance[grasp, contact]:.4g} m from the surface "
            f"(more than {MAX_INITIAL_OFFSET:g} x L = {MAX_INITIAL_OFFSET * scale:.4g} m); {advice}",
            argument,
        )


def _check_settings(step: float, max_move: float, tol: float, max_steps: int) -> int:
    as_positive(step, "step")
    as_positive(max_move, "max_move")
    as_positive(tol, "tol")
    if int(max_steps) != max_steps or max_steps < 0:
        raise InvalidInputError(f"max_steps must be a non-negative integer, got {max_steps!r}", "max_steps")
    return int(max_steps)


def refine_batch(
    surface: Surface,
    initial: ArrayLike,
    law: LawLike = "exact",
    *,
    hand: Any = None,
    limits: Any = None,
    solver: Any = None,
    step: float = DEFAULT_STEP,
    max_move: float = DEFAULT_MAX_MOVE,
    tol: float = DEFAULT_TOL,
    max_steps: int = DEFAULT_MAX_STEPS,
    length_scale: float | None = None,
    closure: ClosureSettings | None = ClosureSettings(),
) -> list[RefineResult]:
    """Refine a batch of grasps in one loop: (B, k, 3) free contacts, or (B, n) hand
    configurations when ``hand`` is given.

    Same arguments as :func:`refine`; returns one :class:`RefineResult` per grasp.
    """
    if hand is not None or limits is not None or solver is not None:
        results = _refine_with_step_qp(
            surface, initial, law, hand=hand, limits=limits, solver=solver, step=step,
            max_move=max_move, tol=tol, max_steps=max_steps, length_scale=length_scale,
        )
        if closure is not None:
            evaluate_closure(surface, results, closure)
        return results
    points = _as_initial_points(initial)
    max_steps = _check_settings(step, max_move, tol, max_steps)
    scale = surface.characteristic_length if length_scale is None else as_positive(length_scale, "length_scale")
    law_instance = get_law(law)
    check_near_surface(
        surface, points, scale, "initial contact", "give contacts on or near the surface "
        "(surface.project(points) puts them on it)", "initial",
    )
    stepper = FreeContactStepper(points.shape[1])
    results = run_refinement(
        surface,
        stepper,
        stepper.initial_state(points),
        law_instance,
        step=step,
        max_move=max_move,
        tol=tol,
        max_steps=max_steps,
        length_scale=scale,
    )
    if closure is not None:
        evaluate_closure(surface, results, closure)
    return results


def _refine_with_step_qp(surface: Surface, initial: ArrayLike, law: LawLike, *, hand: Any, **options: Any) -> list[RefineResult]:
    """Every step a QP (:mod:`graspqp.step`): a hand's configurations, or free contacts under limits."""
    from .hands import FreeContacts
    from .step import refine_hand_batch

    if hand is None:
        # Limits or a solver without a hand: free contacts (q = positions, J = I) under the step QP.
        points = _as_initial_points(initial)
        hand = FreeContacts(points.shape[1], fingertip_radius=surface.fingertip_radius)
        initial = points.reshape(points.shape[0], -1)
    else:
        initial = np.asarray(initial, dtype=np.float64)
        if initial.ndim == 1:
            initial = initial[None]
    return refine_hand_batch(surface, hand, initial, law, **options)


def refine(
    surface: Surface,
    initial: ArrayLike,
    law: LawLike = "exact",
    *,
    hand: Any = None,
    limits: Any = None,
    solver: Any = None,
    step: float = DEFAULT_STEP,
    max_move: float = DEFAULT_MAX_MOVE,
    tol: float = DEFAULT_TOL,
    max_steps: int = DEFAULT_MAX_STEPS,
    length_scale: float | None = None,
    closure: ClosureSettings | None = ClosureSettings(),
) -> RefineResult:
    """Refine one grasp on ``surface``: free-floating contacts, or a hand under limits.

    Without ``hand``, ``limits`` or ``solver`` the contacts float freely (the paper's
    Experiment 1): each step moves them by the law's displacement and puts them back on
    the surface. With any of them, every step is the QP of :mod:`graspqp.step`
    (½‖J Δq − Δx*‖² + ½λ‖Δq‖² under the limits), solved by ``solver``.

    Args:
        surface: the surface the contacts (fingertip centres) move on.
        initial: (k, 3) initial contacts, k >= 2, on or near the surface (they are put
            on it first; farther than 0.1 L is an error) — or, with ``hand``, the hand's
            (n,) initial configuration.
        law: a :class:`~graspqp.laws.Law` or its name: "force", "moment", "exact",
            "approximate", "switching".
        hand: a :class:`~graspqp.hands.Hand` (``FreeContacts``, ``TwoFingerGripper``).
        limits: the :mod:`graspqp.limits` to obey (None: the hand's default limits).
        solver: QP backend name or :class:`~graspqp.solvers.QPSolver` (None: the default).
        step: h, dimensionless; each iteration moves contacts by h · L · u̇.
        max_move: cap on each contact's move per iteration, as a fraction of L.
        tol: converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol.
        max_steps: iteration budget.
        length_scale: L in metres (default: ``surface.characteristic_length``).
        closure: friction model for the final grasp's force-closure verdict and ε
            (default μ = 0.5, soft contacts, 8 edges); None skips it.

    Returns:
        :class:`RefineResult` with ``converged``, ``points``, ``normals``, ``steps``,
        ``history`` (per iteration ‖f‖ and ‖m‖/L), ``closure`` (``is_force_closure``,
        ``margin``, ``rank``) and ``quality`` (``epsilon``, ``status``).

    Raises:
        InvalidInputError: bad shapes, NaN, fewer than two contacts, contacts off the
            surface, non-positive settings.
        UnknownNameError: an unknown law name.
    """
    if hand is None:
        points = _as_initial_points(initial)
        if points.shape[0] != 1:
            raise InvalidInputError("refine() takes one grasp (k, 3); use refine_batch() for (B, k, 3)", "initial")
    else:
        points = np.asarray(initial, dtype=np.float64)
        if points.ndim != 1:
            raise InvalidInputError(
                f"with a hand, refine() takes one (n,) configuration, got shape {points.shape}; "
                "use refine_batch() for (B, n)", "initial")
    return refine_batch(
        surface,
        points,
        law,
        hand=hand,
        limits=limits,
        solver=solver,
        step=step,
        max_move=max_move,
        tol=tol,
        max_steps=max_steps,
        length_scale=length_scale,
        closure=closure,
    )[0]
