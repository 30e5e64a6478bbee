"""Speed of one Barrett-like hand step (issue 13's target: ≤ 300 µs median with collision limits).

The configurations are drawn from towel-roll trajectories of :func:`graspqp.hands.barrett_hand`
(two contacts, virtual finger 1+2) with the collision limits, as
:func:`~graspqp.bench.towel_roll_configurations` draws the gripper's; each is timed part by
part and whole by :func:`~graspqp.bench.whole_step_timings` (sense, build, solve, integrate),
with and without the collision limits. Kept apart from the gripper's timing so that the two
can change independently.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

__all__ = ["BARRETT_STEP_TARGET", "barrett_step_speed"]

#: Median seconds of one Barrett-like hand step with collision limits (issue 13).
BARRETT_STEP_TARGET = 300e-6


def _barrett_configurations(count: int, seed: int) -> tuple[Any, Any, dict[str, list], np.ndarray]:
    from ..hands import barrett_hand
    from ..limits import ObjectObstacle
    from ..refinement import refine_batch, towel_roll_starts
    from .scenes import limit_sets, penetration_watcher, towel_roll_surface

    hand = barrett_hand(2)
    surface = towel_roll_surface(hand)
    obstacle = ObjectObstacle(surface)
    starts, _ = towel_roll_starts(hand, surface, penetration_watcher(obstacle), 6, seed)
    sets = limit_sets(hand, surface, obstacle)
    results = refine_batch(surface, starts, "approximate", hand=hand, limits=sets["with_limits"], max_steps=400,
                           closure=None)
    configurations = np.concatenate([r.configuration[:-1] for r in results])
    rng = np.random.default_rng(0)
    chosen = configurations[np.sort(rng.choice(len(configurations), size=min(count, len(configurations)),
                                               replace=False))]
    return surface, hand, sets, chosen


def barrett_step_speed(count: int = 60, repeats: int = 11, seed: int = 2010) -> dict[str, Any]:
    """Median seconds per part of the Barrett-like hand's step, with and without collision limits."""
    from .step_speed import whole_step_timings

    load = os.getloadavg()
    surface, hand, sets, chosen = _barrett_configurations(count, seed)
    steps = {name: whole_step_timings(surface, hand, sets[key], chosen, repeats)
             for name, key in (("with collision limits", "with_limits"), ("joint and step limits only", "without_limits"))}
    whole = steps["with collision limits"]["whole"]
    return {"hand": hand.describe(), "configurations_timed": int(len(chosen)), "whole_step": steps,
            "target_s": BARRETT_STEP_TARGET, "target_met": whole <= BARRETT_STEP_TARGET,
            "load_average": {"start": load, "end": os.getloadavg()}}
