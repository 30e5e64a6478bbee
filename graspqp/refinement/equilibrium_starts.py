r"""Starts at free-contact equilibria: a hand placed by IK on grasps its free contacts converge to.

A hand with k ≥ 3 contacts cannot be put on a fingertip pair by ``from_contacts``; what it
can be put on is a grasp of k free contacts. :func:`equilibrium_starts`:

1. draws ``count`` settled starts of the hand
   (:func:`~graspqp.refinement.model_starts.settled_starts`, seed ``seed``: the hand dropped
   around the object, its fingertips pulled onto the surface);
2. refines their fingertips as free contacts by the ``law`` for at most :data:`FREE_STEPS`
   steps (:func:`~graspqp.refinement.refine_batch`, no closure): the equilibrium nearest, in
   the free law's flow, to where the hand already reaches;
3. places the hand on each converged equilibrium (‖f‖, ‖m‖/L ≤ tol, on the surface) whose
   every fingertip centre is at least ρ + :data:`TABLE_MARGIN` above the table, by damped
   least-squares IK from its settled start
   (:func:`graspqp.hands.contact_placement.place_on_points`), accepting a placement inside
   the joint bounds with every body clear of the object and the table by its safety
   distance plus ``margin`` (:func:`~graspqp.refinement.starts.clear_of_obstacles`, convex
   pieces). When every IK solution collides, the hand is instead *driven* there from its
   settled start under its limits (:func:`approach_targets`: up to :data:`APPROACH_STEPS`
   step QPs with Δx*ᵢ the tangent part of tᵢ − xᵢ, at most :data:`APPROACH_MOVE` long, the
   normal term keeping the fingertips on the surface, the collision rows keeping the links
   at their safety distances), accepted when every fingertip ends within
   :data:`APPROACH_TOLERANCE` of its target, inside the joint bounds, every body at least its
   safety distance less :data:`DRIVEN_SLACK` from the obstacles;
4. returns, per settled start, its placement when there is one, else the settled start
   itself, and in :class:`EquilibriumStarts` how many were placed and why the others were not.

Deterministic by seed: the settled starts draw from ``numpy.random.default_rng(seed)``,
the IK's assignment order from ``default_rng([EQUILIBRIUM_STREAM, i])`` for start i.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import as_instance
from ..hands.base import Hand
from ..surfaces.base import Surface
from .starts import check_start_count, clear_of_obstacles

__all__ = ["APPROACH_MOVE", "APPROACH_STEPS", "APPROACH_TOLERANCE", "DRIVEN_SLACK", "approach_targets", "fingertip_floor", "obstacle_watcher", "EQUILIBRIUM_STREAM", "EquilibriumStarts", "FREE_STEPS", "PLACEMENT_MARGIN", "TABLE_MARGIN",
           "equilibrium_starts"]

Array = NDArray[np.float64]

#: Free-contact steps per candidate.
FREE_STEPS = 800
#: A candidate's fingertip centres are at least ρ + this (m) above the table.
TABLE_MARGIN = 0.002
#: Clearance (m) beyond the safety distances that a placement keeps: small, since at an
#: equilibrium the links sit close to the object (the collision limits hold them at d_safe).
PLACEMENT_MARGIN = 0.0005
#: Step QPs, the longest tangent displacement per step (m) and the largest final fingertip
#: error (m) of a placement driven under the limits (module docstring, step 3).
APPROACH_STEPS, APPROACH_MOVE, APPROACH_TOLERANCE = 120, 0.005, 0.001
#: A driven placement may sit at the safety distances (the limits hold it there), up to this
#: linearisation slack (m).
DRIVEN_SLACK = 1e-4
#: The first entry of the seed of start i's IK assignment order, [EQUILIBRIUM_STREAM, i].
EQUILIBRIUM_STREAM = 104729


@dataclass(frozen=True)
class EquilibriumStarts:
    """(count, n) ``configurations`` (placed or settled, module docstring step 4); ``placed``:
    how many are placed on an equilibrium; ``equilibria``: free runs that converged;
    ``above_table``: of those, how many clear the table; ``reasons``: why the others were not placed."""

    configurations: Array
    placed: int
    equilibria: int
    above_table: int
    reasons: tuple[str, ...]


def obstacle_watcher(surface: Surface, table_height: float | None) -> Any:
    """A :class:`~graspqp.limits.CollisionLimit` on the object and, with a height, the table."""
    from ..limits import CollisionLimit, ObjectObstacle, TablePlane

    obstacles: list[Any] = [ObjectObstacle(surface)]
    if table_height is not None:
        obstacles.append(TablePlane(table_height))
    return CollisionLimit(obstacles)


def fingertip_floor(surface: Surface, table_height: float | None) -> float:
    """The lowest z (m) of a reachable fingertip centre: table + ρ + :data:`TABLE_MARGIN` (−∞ without a table)."""
    return -np.inf if table_height is None else table_height + surface.fingertip_radius + TABLE_MARGIN


def approach_targets(hand: Any, surface: Surface, q: Array, targets: Array, limits: list[Any], solver: Any) -> Array:
    """q after up to :data:`APPROACH_STEPS` step QPs towards ``targets`` under ``limits`` (module docstring, step 3)."""
    from .model_starts import drive_fingertips

    def towards(x: Array, query: Any) -> Array | None:
        error = targets - x
        if float(np.max(np.linalg.norm(error, axis=1))) <= 0.1 * APPROACH_TOLERANCE:
            return None
        tangent = error - np.einsum("ij,ij->i", error, query.normal)[:, None] * query.normal
        length = np.linalg.norm(tangent, axis=1, keepdims=True)
        return tangent * np.minimum(1.0, APPROACH_MOVE / np.maximum(length, 1e-12))

    return drive_fingertips(hand, surface, q, limits, solver, APPROACH_STEPS, towards)


def equilibrium_starts(surface: Surface, hand: Any, count: int, seed: Any = 0, table_height: float | None = None,
                       law: Any = "exact", margin: float = PLACEMENT_MARGIN) -> EquilibriumStarts:
    """``count`` configurations of ``hand``, on free-contact equilibria where it can be placed (module docstring).

    Raises:
        InvalidInputError: not a Surface or a Hand, a bad count, fewer than ``count`` settled starts.
    """
    from ..hands.contact_placement import place_on_points
    from ..limits import default_limits
    from ..solvers import make_solver
    from .api import refine_batch
    from .model_starts import settled_starts

    as_instance(surface, Surface, "surface")
    as_instance(hand, Hand, "hand")
    count = check_start_count(count)
    if count == 0:
        return EquilibriumStarts(np.empty((0, hand.dof)), 0, 0, 0, ())
    watcher = obstacle_watcher(surface, table_height)
    settled = settled_starts(surface, hand, count, seed, table_height=table_height)
    results = refine_batch(surface, hand.fingertips(settled), law, max_steps=FREE_STEPS, closure=None)
    limits, solver = default_limits(hand, surface, table_height=table_height), make_solver(None)
    floor = fingertip_floor(surface, table_height)

    def is_clear(q: Array, slack: float = margin) -> bool:
        return hand.within_bounds(q, tol=1e-9) and clear_of_obstacles(hand, watcher, q, slack, exact=False)

    pool, reasons, placed, equilibria, above = [], [], 0, 0, 0
    for i, (start, result) in enumerate(zip(settled, results)):
        pool.append(start)
        if not result.converged:
            continue
        equilibria += 1
        if float(np.min(result.points[:, 2])) < floor:
            reasons.append(f"start {i}: a fingertip of the equilibrium is below the table + rho + {TABLE_MARGIN} m")
            continue
        above += 1
        placement = place_on_points(hand, result.points, is_clear=is_clear, initial=start,
                                    seed=[EQUILIBRIUM_STREAM, i])
        q = placement.configuration
        if q is None:
            q = approach_targets(hand, surface, start, result.points, limits, solver)
            error = float(np.max(np.linalg.norm(hand.fingertips(q) - result.points, axis=1)))
            clear = is_clear(q, -DRIVEN_SLACK)
            if error > APPROACH_TOLERANCE or not clear:
                reasons.append(f"start {i}: {placement.reason}; driven under the limits it ends {error:.3g} m "
                               f"from the targets{'' if clear else ', not clear'}")
                continue
        pool[-1] = q
        placed += 1
    return EquilibriumStarts(np.stack(pool), placed, equilibria, above, tuple(reasons))
