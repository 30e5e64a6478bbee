"""Small problem sets made on the fly, for when the recorded ones are not at hand (an installed package)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import as_count
from .arguments import MAX_PROBLEMS, as_seed, as_steps, as_trials
from .problem_sets import ProblemSet, problem_set_from_runs

__all__ = ["generate_problem_sets"]


def _towel_roll_starts(hand: Any, surface: Any, watcher: Any, count: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """Side/side fingertip pairs on the roll, palm spun about their line until every body is 4 mm clear."""
    from ..refinement.starts import roll_side_pair, spun_starts

    def clear(q: NDArray[np.float64]) -> bool:
        return min(watcher.clearances(hand, q).values()) > 0.004

    return spun_starts(hand, roll_side_pair(surface), clear, count, rng)


def _experiment1_set(seed: int, count: int, max_steps: int, rng: np.random.Generator) -> ProblemSet:
    from ..hands import FreeContacts
    from ..refinement import refine_batch
    from ..surfaces import Ellipsoid

    ellipsoid = Ellipsoid((1.0, 2.0, 3.0))
    runs = []
    for law in ("exact", "approximate", "switching"):
        starts = ellipsoid.sample(2, rng=rng).reshape(1, 6)
        results = refine_batch(ellipsoid, starts, law, hand=FreeContacts(2), max_steps=max_steps, record_problems=True,
                               closure=None)
        runs.append((results, ellipsoid, "soft"))
    return problem_set_from_runs("experiment1", runs, count, seed, {
        "source": "graspqp.bench.generate_problem_sets (free contacts, ellipsoid 1, 2, 3)",
        "labels": ["exact", "approximate", "switching"]})


def _towel_roll_set(seed: int, count: int, trials: int, max_steps: int, rng: np.random.Generator) -> ProblemSet:
    from ..hands import TwoFingerGripper
    from ..limits import CollisionLimit, JointLimit, ObjectObstacle, StepLimit, TablePlane
    from ..refinement import refine_batch
    from ..surfaces import Cylinder

    gripper = TwoFingerGripper()
    roll = Cylinder(0.05, 0.20, gripper.fingertip_radius, center=(0.0, 0.0, 0.10))
    obstacles = [ObjectObstacle(roll), TablePlane(0.0)]
    limits = [JointLimit(), StepLimit(length=0.2 * roll.characteristic_length, angle=0.2), CollisionLimit(obstacles)]
    starts = _towel_roll_starts(gripper, roll, CollisionLimit(obstacles, safety_distance=0.0), trials, rng)
    results = refine_batch(roll, starts, "approximate", hand=gripper, restarts=0, limits=limits, max_steps=max_steps,
                           record_problems=True, closure=None)
    return problem_set_from_runs("towel_roll", [(results, roll, "soft")], count, seed, {
        "source": "graspqp.bench.generate_problem_sets (gripper, analytic towel roll, collision limits)",
        "labels": ["towel roll"]})


def generate_problem_sets(seed: int = 0, count: int = 40, trials: int = 2, max_steps: int = 400) -> dict[str, ProblemSet]:
    """Small problem sets made on the fly, for when the recorded ones are not at hand.

    ``experiment1``: free contacts on the ellipsoid with semi-axes 1, 2, 3 under the step QP,
    one start per law (exact, approximate, switching); ``towel_roll``: the two-finger gripper
    on an analytic cylinder (0.05 m x 0.20 m) standing on a table, joint, step and collision
    limits, ``trials`` seeded side/side starts. ``count`` problems each (fewer if the runs
    pose fewer). One generator seeded with ``seed`` draws every start, in that order.

    Raises:
        InvalidInputError: a bad seed, count not within [1, MAX_PROBLEMS], trials not within
            [1, MAX_TRIALS], max_steps not within [1, MAX_STEPS].
    """
    seed, count = as_seed(seed), as_count(count, "count", low=1, high=MAX_PROBLEMS)
    trials, max_steps = as_trials(trials, low=1), as_steps(max_steps, low=1)
    rng = np.random.default_rng(seed)
    sets = {"experiment1": _experiment1_set(seed, count, max_steps, rng)}
    sets["towel_roll"] = _towel_roll_set(seed, count, trials, max_steps, rng)
    return sets
