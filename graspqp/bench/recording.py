"""Recording the solver comparison's test set: the step QPs of real runs (``benchmarks/solvers.py``).

* ``experiment1``: the paper's Experiment 1 setting, free contacts on the ellipsoid with
  semi-axes 1, 2, 3 moved by the step QP (:class:`graspqp.hands.FreeContacts`, default
  limits: joint and step bounds), 4 seeded starts for each of the exact, approximate and
  switching laws with 2 contacts, and 3 starts of the exact law with 3 contacts;
* ``towel_roll``: the two-finger gripper on the towel roll with joint, step and collision
  limits, 6 of Experiment 2's starts;
* ``bottles``: the same gripper and limits on the two YCB bottles, 3 of Experiment 3's
  starts each;

each subsampled to ``count`` problems across trials and kinds of step
(:func:`~graspqp.bench.problem_set_from_runs`), with the runs' final grasps. The metadata
name ``benchmarks/solvers.py``, which records and saves them.

Every recorder checks its arguments first (``_recording_arguments``): a seed within
[0, MAX_SEED], a count within [1, MAX_PROBLEMS], a callable progress.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable

from .._validate import as_count, as_path
from .arguments import MAX_PROBLEMS, as_progress, as_seed
from .problem_sets import PROBLEM_SET_FILES, ProblemSet, data_directory, problem_set_from_runs, save_problem_set
from .scenes import BOTTLES, GRIPPER_LAW, GRIPPER_MAX_STEPS, bottle_surface, limit_sets, penetration_watcher, towel_roll_surface

__all__ = ["PROBLEMS_PER_SET", "record_bottles", "record_experiment1", "record_problem_sets", "record_towel_roll"]

#: Problems kept per recorded set.
PROBLEMS_PER_SET = 100
Progress = Callable[[str], None]


def _quiet(message: str) -> None:
    """The default progress: say nothing."""


def _recording_arguments(seed: object, count: object, progress: object) -> tuple[int, int, Progress]:
    """The checked (seed, count, progress) of a recorder; InvalidInputError naming the bad one."""
    as_progress(progress)
    return as_seed(seed), as_count(count, "count", low=1, high=MAX_PROBLEMS), progress or _quiet  # type: ignore[return-value]


def record_experiment1(seed: int, count: int = PROBLEMS_PER_SET, progress: Progress = _quiet) -> ProblemSet:
    """Free contacts on Ellipsoid(1, 2, 3) through the step QP (see the module docstring)."""
    seed, count, progress = _recording_arguments(seed, count, progress)
    from ..hands import FreeContacts
    from ..refinement import refine_batch
    from ..surfaces import Ellipsoid

    ellipsoid = Ellipsoid((1.0, 2.0, 3.0))
    runs, labels = [], []
    for offset, (law, contacts, starts) in enumerate(
        (("exact", 2, 4), ("approximate", 2, 4), ("switching", 2, 4), ("exact", 3, 3))
    ):
        initial = ellipsoid.sample(contacts * starts, rng=seed + offset).reshape(starts, 3 * contacts)
        results = refine_batch(ellipsoid, initial, law, hand=FreeContacts(contacts), record_problems=True, closure=None)
        runs.append((results, ellipsoid, "soft" if contacts == 2 else "hard"))
        labels.append(f"{law}, {contacts} contacts")
        progress(f"experiment1 {labels[-1]}: {[r.status for r in results]}")
    return problem_set_from_runs("experiment1", runs, count, seed, {
        "source": "benchmarks/solvers.py: free contacts on Ellipsoid(1, 2, 3) through the step QP, default limits",
        "labels": labels,
    })


def record_towel_roll(seed: int, count: int = PROBLEMS_PER_SET, progress: Progress = _quiet) -> ProblemSet:
    """The gripper on the towel roll with collision limits, 6 of Experiment 2's starts."""
    seed, count, progress = _recording_arguments(seed, count, progress)
    from ..hands import TwoFingerGripper
    from ..limits import ObjectObstacle
    from ..refinement import refine_batch, towel_roll_starts

    gripper = TwoFingerGripper()
    surface = towel_roll_surface(gripper)
    obstacle = ObjectObstacle(surface)
    starts, kinds = towel_roll_starts(gripper, surface, penetration_watcher(obstacle), 6, seed)
    limits = limit_sets(gripper, surface, obstacle)["with_limits"]
    results = refine_batch(surface, starts, GRIPPER_LAW, hand=gripper, restarts=0, limits=limits, max_steps=GRIPPER_MAX_STEPS,
                           record_problems=True, closure=None)
    progress(f"towel_roll: {[r.status for r in results]}")
    return problem_set_from_runs("towel_roll", [(results, surface, "soft")], count, seed, {
        "source": "benchmarks/solvers.py: gripper on the towel roll with collision limits (benchmarks/towel_roll.py "
                  f"starts and limits, {GRIPPER_LAW} law)",
        "labels": ["towel roll"],
        "start_kinds": kinds,
    })


def record_bottles(seed: int, count: int = PROBLEMS_PER_SET, progress: Progress = _quiet) -> ProblemSet:
    """The gripper on the two bottles with collision limits, 3 of Experiment 3's starts each."""
    seed, count, progress = _recording_arguments(seed, count, progress)
    from ..hands import TwoFingerGripper
    from ..limits import ObjectObstacle
    from ..refinement import bottle_starts, refine_batch

    gripper = TwoFingerGripper()
    runs, labels = [], []
    for index, (name, spec) in enumerate(BOTTLES.items()):
        surface = bottle_surface(name, gripper)
        obstacle = ObjectObstacle(surface)
        starts, _ = bottle_starts(gripper, surface, penetration_watcher(obstacle), 3, seed + index)
        limits = limit_sets(gripper, surface, obstacle)["with_limits"]
        results = refine_batch(surface, starts, GRIPPER_LAW, hand=gripper, restarts=0, limits=limits, max_steps=GRIPPER_MAX_STEPS,
                               record_problems=True, closure=None)
        runs.append((results, surface, "soft"))
        labels.append(f"{name} (meshes/{spec['mesh']}.stl)")
        progress(f"bottles {name}: {[r.status for r in results]}")
    return problem_set_from_runs("bottles", runs, count, seed, {
        "source": f"benchmarks/solvers.py: gripper on the YCB bottles with collision limits ({GRIPPER_LAW} law)",
        "labels": labels,
    })


def record_problem_sets(seed: int, directory: str | Path | None = None, progress: Progress = _quiet) -> dict[str, ProblemSet]:
    """Record every set of the module docstring and save it to ``directory`` (default
    :func:`~graspqp.bench.data_directory`) as :data:`~graspqp.bench.PROBLEM_SET_FILES`; each
    set's ``source`` becomes its file (relative to the working directory when inside it)."""
    seed, _, progress = _recording_arguments(seed, PROBLEMS_PER_SET, progress)
    directory = data_directory() if directory is None else as_path(directory, "directory")
    sets = {}
    for name, recorder in (("experiment1", record_experiment1), ("towel_roll", record_towel_roll),
                           ("bottles", record_bottles)):
        started = time.perf_counter()
        problem_set = recorder(seed, progress=progress)
        path = save_problem_set(directory / PROBLEM_SET_FILES[name], problem_set)
        problem_set.source = str(path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path)
        progress(f"recorded {len(problem_set.problems)} problems to {path} ({path.stat().st_size / 1024:.0f} KiB, "
                 f"{time.perf_counter() - started:.1f} s)")
        sets[name] = problem_set
    return sets
