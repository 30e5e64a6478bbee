"""The refinement loop: follow a control law until unit frictionless equilibrium.

One iteration, for every grasp of a batch at once::

    fingertip centres ──> Surface.query ──> residuals (f, m, Ĵ_f, Ĵ_m, K)
      ──> law: u̇ ──> desired displacement Δx* = h · L · u̇ (capped per contact at max_move · L)
      ──> stepper: new configuration (free contacts: x + Δx*, put back on the surface
          by the next query; a hand: the step QP of :mod:`graspqp.step`)

The :class:`Stepper` is the one seam between the laws and how contacts move: refinement of
free-floating contacts (the paper's Experiment 1, :mod:`~graspqp.refinement.free`) and of a
hand under limits (:mod:`~graspqp.refinement.hand`) share the loop, the stopping rule and
the result type.

Defaults (:class:`LoopSettings`; the paper gives no step size or stopping rule; chosen so
that every bundled object converges without tuning, see ``benchmarks/paper_experiment1.py``):

* ``step`` h = 0.05: displacement per iteration h · L · u̇, L the length scale (the
  surface's characteristic length by default: moments enter the laws as m / L and steps as
  h · L, so a grasp of a scaled copy of an object follows the scaled trajectory);
* ``max_move`` = 0.05: each contact's move capped at 0.05 · L;
* ``tol`` = 1e-4: converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol;
* ``max_steps`` = 2000.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._linalg import norm
from .._validate import as_positive
from ..errors import InvalidInputError
from ..laws import Law
from ..residuals import Residuals, residuals_from_surface
from ..surfaces.base import Surface
from .result import RefineResult

__all__ = [
    "DEFAULT_MAX_MOVE",
    "DEFAULT_MAX_STEPS",
    "DEFAULT_STEP",
    "DEFAULT_TOL",
    "MAX_INITIAL_OFFSET",
    "LoopSettings",
    "Stepper",
    "check_near_surface",
    "run_refinement",
]

Array = NDArray[np.float64]

DEFAULT_STEP = 0.05
DEFAULT_MAX_MOVE = 0.05
DEFAULT_TOL = 1e-4
DEFAULT_MAX_STEPS = 2000
#: Initial contacts farther than this (times L) from the surface are refused as "off the surface".
MAX_INITIAL_OFFSET = 0.1


@dataclass(frozen=True)
class LoopSettings:
    """The loop's step size and stopping rule, validated on construction.

    Attributes:
        step: h > 0, dimensionless; each iteration moves contacts by h · L · u̇.
        max_move: > 0, cap on each contact's move per iteration, as a fraction of L.
        tol: > 0; converged when ‖f‖ ≤ tol and ‖m‖ / L ≤ tol.
        max_steps: iteration budget, an integer ≥ 0 (stored as int).

    Raises:
        InvalidInputError: a non-positive step, max_move or tol, or a max_steps that is not
            a non-negative integer.
    """

    step: float = DEFAULT_STEP
    max_move: float = DEFAULT_MAX_MOVE
    tol: float = DEFAULT_TOL
    max_steps: int = DEFAULT_MAX_STEPS

    def __post_init__(self) -> None:
        as_positive(self.step, "step")
        as_positive(self.max_move, "max_move")
        as_positive(self.tol, "tol")
        if int(self.max_steps) != self.max_steps or self.max_steps < 0:
            raise InvalidInputError(f"max_steps must be a non-negative integer, got {self.max_steps!r}", "max_steps")
        object.__setattr__(self, "max_steps", int(self.max_steps))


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

    def finish(self, index: int, result: RefineResult, surface: Surface) -> RefineResult:
        """Complete grasp ``index``'s result with the stepper's own records and checks (none by default)."""
        return result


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


class _Trace:
    """Every grasp's iterations, filled as the loop runs: residuals, positions, final state."""

    def __init__(self, batch: int, count: int, dof: int, max_steps: int) -> None:
        self.history = np.full((batch, max_steps + 1, 2), np.nan)
        self.trajectory = np.full((batch, max_steps + 1, count, 3), np.nan)
        self.configurations = np.full((batch, max_steps + 1, dof), np.nan)
        self.steps = np.full(batch, max_steps)
        self.converged = np.zeros(batch, dtype=bool)
        self.statuses = np.full(batch, "max_steps", dtype=object)
        self.points = np.zeros((batch, count, 3))
        self.contacts = np.zeros((batch, count, 3))
        self.normals = np.zeros((batch, count, 3))
        self.force = np.zeros((batch, 3))
        self.moment = np.zeros((batch, 3))

    def record(self, iteration: int, active: NDArray[np.int64], errors: tuple[Array, Array], residuals: Residuals,
               current: Array) -> None:
        self.history[active, iteration, 0] = errors[0]
        self.history[active, iteration, 1] = errors[1]
        self.trajectory[active, iteration] = residuals.points
        self.configurations[active, iteration] = current

    def finish(self, iteration: int, finished: NDArray[np.int64], rows: NDArray[np.bool_], residuals: Residuals,
               contacts: Array) -> None:
        """Freeze the grasps ``finished`` (rows ``rows`` of the active ones) at this iteration."""
        self.steps[finished] = iteration
        self.points[finished] = residuals.points[rows]
        self.contacts[finished] = contacts[rows]
        self.normals[finished] = residuals.normals[rows]
        self.force[finished] = residuals.force[rows]
        self.moment[finished] = residuals.moment[rows]

    def result(self, index: int, law: Law, length_scale: float) -> RefineResult:
        taken = int(self.steps[index])
        return RefineResult(
            converged=bool(self.converged[index]),
            status=str(self.statuses[index]),
            points=self.points[index],
            contacts=self.contacts[index],
            normals=self.normals[index],
            steps=taken,
            history=self.history[index, : taken + 1],
            trajectory=self.trajectory[index, : taken + 1],
            law=repr(law),
            length_scale=length_scale,
            force=self.force[index],
            moment=self.moment[index],
            configuration=self.configurations[index, : taken + 1],
        )


def run_refinement(
    surface: Surface,
    stepper: Stepper,
    state: NDArray[np.float64],
    law: Law,
    settings: LoopSettings | None = None,
    length_scale: float | None = None,
) -> list[RefineResult]:
    """The loop shared by every stepper, for a (B, n) batch of validated configurations.

    Grasps that converge (‖f‖ ≤ tol and ‖m‖/L ≤ tol) are frozen; so are grasps the stepper
    halts (:meth:`Stepper.halted`); the rest go on until ``settings.max_steps``. Each result
    is completed by :meth:`Stepper.finish`.

    Args:
        settings: h, max_move, tol, max_steps (default :class:`LoopSettings`).
        length_scale: L in metres (default ``surface.characteristic_length``).
    """
    settings = settings or LoopSettings()
    scale = surface.characteristic_length if length_scale is None else length_scale
    trace = _Trace(state.shape[0], stepper.contact_count, state.shape[1], settings.max_steps)
    count = stepper.contact_count
    active = np.arange(state.shape[0])
    current = state.copy()
    hint: NDArray[np.int64] | None = None
    move_cap = settings.max_move * scale
    for iteration in range(settings.max_steps + 1):
        query = surface.query(stepper.fingertips(current).reshape(-1, 3), hint=hint)
        residuals = residuals_from_surface(query, active.size, scale)
        force_error, moment_error = residuals.force_error, residuals.moment_error
        trace.record(iteration, active, (force_error, moment_error), residuals, current)
        contacts = query.contact.reshape(active.size, count, 3)
        done = (force_error <= settings.tol) & (moment_error <= settings.tol)
        finishing = done | (iteration == settings.max_steps)
        if np.any(finishing):
            trace.converged[active[done]] = True
            trace.statuses[active[done]] = "converged"
            trace.finish(iteration, active[finishing], finishing, residuals, contacts)
        keep = ~finishing
        if not np.any(keep):
            break
        desired = settings.step * scale * law.displacement(residuals)
        # Cap each contact's move: the law is built from local measurements only.
        lengths = norm(desired)
        desired *= np.minimum(1.0, move_cap / np.maximum(lengths, 1e-300))[..., None]
        distance = query.distance.reshape(active.size, count)
        advanced = stepper.advance(current, active, residuals, distance, desired)
        # A stepper may stop a grasp it cannot move (e.g. no QP backend solved its step):
        # it ends here, where it is, with the stepper's status.
        halted = stepper.halted(active) & keep
        if np.any(halted):
            trace.statuses[active[halted]] = [stepper.halt_status(int(index)) for index in active[halted]]
            trace.finish(iteration, active[halted], halted, residuals, contacts)
            keep &= ~halted
            if not np.any(keep):
                break
        active = active[keep]
        current = advanced[keep]
        hint = query.feature.reshape(-1, count)[keep].reshape(-1)
    return [stepper.finish(index, trace.result(index, law, scale), surface) for index in range(state.shape[0])]
