"""The loop's per-grasp bookkeeping: the current iterates, and the record that becomes each RefineResult.

:class:`Iterate` holds, for the active grasps of a batch, the configuration, the surface
query's fields and the residuals of the current (accepted) iterate; :class:`RunLog` keeps every
grasp's history, trajectory, status, best feasible grasp (:class:`~graspqp.refinement.outcomes.BestTracker`)
and step-rule counters, and builds the :class:`~graspqp.refinement.RefineResult` of each.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..laws import Law
from ..residuals import Residuals, residuals_from_surface
from ..surfaces.base import Surface
from .outcomes import BestTracker, Grasp, Outcome, classify_budget_end
from .result import RefineResult

if TYPE_CHECKING:
    from .loop import Stepper

__all__ = ["Iterate", "RunLog"]

Array = NDArray[np.float64]

_FIELDS = ("points", "normals", "tangents", "curvature", "positions", "force", "moment")


def merge_residuals(mask: NDArray[np.bool_], new: Residuals, old: Residuals) -> Residuals:
    """Residuals taking the rows of ``new`` where ``mask`` and of ``old`` elsewhere."""
    values = {}
    for name in _FIELDS:
        a, b = getattr(new, name), getattr(old, name)
        values[name] = np.where(mask.reshape((-1,) + (1,) * (a.ndim - 1)), a, b)
    return replace(old, **values)


def take_residuals(residuals: Residuals, rows: NDArray[np.bool_]) -> Residuals:
    """The residuals of the grasps ``rows`` only."""
    return replace(residuals, **{name: getattr(residuals, name)[rows] for name in _FIELDS})


class Iterate:
    """The current iterates of the active grasps: (b, n) state, (b, k) signed distances,
    (b, k, 3) physical contacts, (b, k) surface features (warm-start hints) and residuals."""

    def __init__(self, state: Array, residuals: Residuals, distance: Array, contacts: Array,
                 feature: NDArray[np.int64]) -> None:
        self.state, self.residuals, self.distance, self.contacts, self.feature = (
            state, residuals, distance, contacts, feature)

    @classmethod
    def query(cls, surface: Surface, stepper: "Stepper", state: Array, length_scale: float,
              hint: NDArray[np.int64] | None = None) -> "Iterate":
        """Query ``surface`` at the fingertips of (b, n) ``state``."""
        count = stepper.contact_count
        result = surface.query(stepper.fingertips(state).reshape(-1, 3), hint=hint)
        batch = state.shape[0]
        distance = result.distance.reshape(batch, count)
        if stepper.projects:
            # Free contacts are the projections by construction: on the surface.
            distance = np.zeros_like(distance)
        return cls(state, residuals_from_surface(result, batch, length_scale), distance,
                   result.contact.reshape(batch, count, 3), result.feature.reshape(batch, count))

    def merge(self, mask: NDArray[np.bool_], other: "Iterate") -> "Iterate":
        """Rows of ``other`` where ``mask``, of ``self`` elsewhere."""
        m2 = mask[:, None]
        return Iterate(np.where(m2, other.state, self.state), merge_residuals(mask, other.residuals, self.residuals),
                       np.where(m2, other.distance, self.distance),
                       np.where(mask[:, None, None], other.contacts, self.contacts),
                       np.where(m2, other.feature, self.feature))

    def take(self, rows: NDArray[np.bool_]) -> "Iterate":
        """The iterates of the grasps ``rows`` only."""
        return Iterate(self.state[rows], take_residuals(self.residuals, rows), self.distance[rows],
                       self.contacts[rows], self.feature[rows])

    def grasp(self, row: int, step: int, touch: float) -> Grasp:
        """Grasp ``row`` as a :class:`~graspqp.refinement.outcomes.Grasp` visited at ``step``."""
        r = self.residuals
        return Grasp(step=step, force_error=float(r.force_error[row]), moment_error=float(r.moment_error[row]),
                     points=r.points[row].copy(), contacts=self.contacts[row].copy(), normals=r.normals[row].copy(),
                     fingertip_distance=self.distance[row].copy(),
                     in_contact=bool(np.max(np.abs(self.distance[row])) <= touch),
                     configuration=self.state[row].copy())


class RunLog:
    """Per-grasp records of a run: histories, final iterates, statuses, best grasps, counters."""

    # Rows held at first; the histories double as the steps taken need them, so memory
    # follows the work done, not the step budget (max_steps may be 10⁷).
    INITIAL_ROWS = 64

    def __init__(self, batch: int, max_steps: int, count: int, dof: int, touch: float) -> None:
        rows = min(max_steps + 1, self.INITIAL_ROWS)
        self.max_rows = max_steps + 1
        self.history = np.full((batch, rows, 2), np.nan)
        self.trajectory = np.full((batch, rows, count, 3), np.nan)
        self.configurations = np.full((batch, rows, dof), np.nan)
        self.steps = np.full(batch, max_steps)
        self.status = np.full(batch, "max_steps", dtype=object)
        self.final: list[Grasp | None] = [None] * batch
        self.force = np.zeros((batch, 3))
        self.moment = np.zeros((batch, 3))
        self.accepted = np.zeros(batch, dtype=np.int64)
        self.escape_steps: list[list[int]] = [[] for _ in range(batch)]
        self.held_by: list[tuple[str, ...]] = [()] * batch
        self.crease_contacts: list[tuple[int, ...]] = [()] * batch
        self.best = BestTracker(batch, touch)
        self.touch = touch

    def escapes(self, index: int) -> int:
        return len(self.escape_steps[index])

    def record(self, iteration: int, active: NDArray[np.int64], now: Iterate) -> None:
        """Record the current iterates at ``iteration`` (and offer them as best grasps)."""
        if iteration >= self.history.shape[1]:
            self._grow(iteration + 1)
        r = now.residuals
        self.history[active, iteration, 0] = r.force_error
        self.history[active, iteration, 1] = r.moment_error
        self.trajectory[active, iteration] = r.points
        self.configurations[active, iteration] = now.state
        self.best.offer(iteration, active, r.force_error, r.moment_error, r.points, now.contacts, r.normals,
                        now.distance, now.state)

    def _grow(self, needed: int) -> None:
        """Double the history rows (NaN-padded) until ``needed`` fit, never past max_steps + 1."""
        rows = self.history.shape[1]
        while rows < needed:
            rows *= 2
        rows = min(rows, self.max_rows)

        def grown(array: NDArray[np.float64]) -> NDArray[np.float64]:
            out = np.full((array.shape[0], rows) + array.shape[2:], np.nan)
            out[:, : array.shape[1]] = array
            return out

        self.history, self.trajectory = grown(self.history), grown(self.trajectory)
        self.configurations = grown(self.configurations)

    def touching(self, now: Iterate) -> NDArray[np.bool_]:
        """(b,) every fingertip within the contact tolerance."""
        return np.max(np.abs(now.distance), axis=1) <= self.touch

    def finish(self, active: NDArray[np.int64], rows: NDArray[np.bool_], iteration: int, now: Iterate,
               statuses: list[str]) -> None:
        """End the grasps ``rows`` of the active ones at ``iteration`` (recorded there) with ``statuses``."""
        for status, row in zip(statuses, np.flatnonzero(rows).tolist()):
            index = int(active[row])
            self.steps[index] = iteration
            self.status[index] = status
            self.final[index] = now.grasp(row, iteration, self.touch)
            self.force[index] = now.residuals.force[row]
            self.moment[index] = now.residuals.moment[row]

    def budget_status(self, index: int, iteration: int) -> str:
        """What a grasp that spent its budget at ``iteration`` ended as (:func:`~graspqp.refinement.outcomes.classify_budget_end`)."""
        # Judge the current attempt only: an escape's jump is not a divergence.
        begin = min(self.escape_steps[index][-1] if self.escape_steps[index] else 0, iteration)
        return classify_budget_end(self.history[index, begin: iteration + 1], self.trajectory[index, begin: iteration + 1])

    def results(self, law: Law, length_scale: float, rule_name: str) -> list[RefineResult]:
        results = []
        for index in range(self.steps.shape[0]):
            taken = int(self.steps[index])
            final = self.final[index]
            assert final is not None
            outcome = Outcome(step_rule=rule_name, accepted_steps=int(self.accepted[index]),
                              escape_steps=tuple(self.escape_steps[index]), held_by=self.held_by[index],
                              crease_contacts=self.crease_contacts[index], contact_tolerance=float(self.touch))
            results.append(RefineResult(
                converged=self.status[index] == "converged", status=str(self.status[index]),
                points=final.points, contacts=final.contacts, normals=final.normals, steps=taken,
                history=self.history[index, : taken + 1], trajectory=self.trajectory[index, : taken + 1],
                law=repr(law), length_scale=length_scale, force=self.force[index].copy(),
                moment=self.moment[index].copy(), configuration=self.configurations[index, : taken + 1],
                final=final, best=self.best.best[index], outcome=outcome,
            ))
        return results
