r"""Can a hand reach the free-contact equilibria of a surface at all? A seeded survey.

:func:`equilibrium_reach` answers, for a k-contact hand, whether a surface has a
k-contact equilibrium the hand can be placed on clear of the object and the table, by
looking wider than the restart pool (:mod:`graspqp.refinement.equilibrium_starts`, which
starts from where the hand already reaches):

1. ``draws`` free k-contact grasps sampled on the surface
   (:func:`~graspqp.refinement.starts.free_contact_starts`, ``numpy.random.default_rng([seed,
   REACH_STREAM])``), refined as free contacts for at most
   :data:`~graspqp.refinement.equilibrium_starts.FREE_STEPS` steps by ``law``;
2. of the converged ones, those with every fingertip centre above the table
   (:func:`~graspqp.refinement.equilibrium_starts.fingertip_floor`);
3. on each, :func:`graspqp.hands.contact_placement.place_on_points` (every assignment and
   fitted start, the null-space slide), judging a pose by its clearance slack
   s(q) = min over body/obstacle pairs of d − d_safe(kind)
   (:func:`~graspqp.refinement.starts.clearance_slack`, convex pieces; −∞ outside the joint
   bounds): *placed* when s ≥ 0; otherwise the largest s over every pose tried on the
   targets says how close it came (s = −d_safe: a link touching the object).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import as_instance
from ..hands.base import Hand
from ..surfaces.base import Surface
from .equilibrium_starts import FREE_STEPS, fingertip_floor, obstacle_watcher
from .starts import check_start_count, clearance_slack, free_contact_starts

__all__ = ["REACH_STREAM", "ReachSurvey", "equilibrium_reach"]

#: The second entry of the survey's seed.
REACH_STREAM = 65537


@dataclass(frozen=True)
class ReachSurvey:
    """``draws`` free grasps refined; ``equilibria`` converged; ``above_table`` of those with every
    fingertip above the table; ``placed`` of those the hand reaches clear; ``best_slack``: per
    equilibrium not placed, the largest clearance slack s (m) of the poses tried on it."""

    draws: int
    equilibria: int
    above_table: int
    placed: int
    best_slack: tuple[float, ...]


def equilibrium_reach(surface: Surface, hand: Any, draws: int, seed: int = 0, table_height: float | None = None,
                      law: Any = "exact") -> ReachSurvey:
    """The survey of the module docstring.

    Raises:
        InvalidInputError: not a Surface or a Hand, a bad count.
    """
    from ..hands.contact_placement import place_on_points
    from .api import refine_batch

    as_instance(surface, Surface, "surface")
    as_instance(hand, Hand, "hand")
    draws = check_start_count(draws, low=1)
    watcher = obstacle_watcher(surface, table_height)
    grasps = free_contact_starts(surface, draws, hand.contact_count, np.random.default_rng([seed, REACH_STREAM]))
    results = refine_batch(surface, grasps, law, max_steps=FREE_STEPS, closure=None)
    equilibria = [r.points for r in results if r.converged]
    above = [x for x in equilibria if float(np.min(x[:, 2])) >= fingertip_floor(surface, table_height)]
    placed, best_slack = 0, []
    for i, points in enumerate(above):
        best = [-np.inf]

        def is_clear(q: Any) -> bool:
            slack = clearance_slack(hand, watcher, q, exact=False) if hand.within_bounds(q, tol=1e-9) else -np.inf
            best[0] = max(best[0], slack)
            return slack >= 0.0

        if place_on_points(hand, points, is_clear=is_clear, seed=[REACH_STREAM, i]).placed:
            placed += 1
        else:
            best_slack.append(float(best[0]))
    return ReachSurvey(draws, len(equilibria), len(above), placed, tuple(best_slack))
