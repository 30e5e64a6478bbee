"""Refined, closure-checked grasps per second per core, per object (``benchmarks/throughput.py``).

Per object (the bundled mustard bottle and YCB scans, never a held-out one) and per setting,
in this one process (one core):

* **load**: :func:`graspqp.load_surface` (mesh load, repair check, offset tables, BVH), as
  the command does, timed; whether the disk cache of tables (:mod:`graspqp.surfaces.table_cache`)
  was warm is recorded;
* **free contacts**: ``trials`` starts of two contacts (:func:`~graspqp.refinement.free_contact_starts`,
  seed 0), :func:`graspqp.refine_batch` in batches of 10 as ``mesh-grasp refine`` does, law
  "exact", every default (step rule, budget, closure verdict with μ = 0.5 soft contacts);
* **gripper**: ``trials`` collision-free starts of :class:`graspqp.TwoFingerGripper` (ρ = 1 cm)
  with a table at the object's base (:func:`~graspqp.refinement.clear_gripper_starts`), one
  :func:`graspqp.refine` call each with :func:`graspqp.default_limits` (joints, step, aperture,
  collision with object and table), law "exact", with refine's default restarts (up to 3 at
  reachable antipodal pairs, trial i's pool seeded i), as ``mesh-grasp refine --hand gripper`` does.

Reported: grasps/s = trials / (refine + closure seconds) — every grasp refined and its closure
judged; the converged fraction and the force-closure fraction beside it, so speed is never
bought with fewer converged trials; and grasps/s including the load (load + starts + refine).
"""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np

from .._validate import as_name
from ..geometry.meshes import bundled_meshes
from ..hands import TwoFingerGripper
from ..limits import default_limits
from ..refinement import clear_gripper_starts, free_contact_starts, refine, refine_batch
from ..refinement.starts import object_base_height
from ..surfaces.load import load_surface
from ..surfaces.table_cache import cache_directory
from .arguments import as_trials
from .scans import ycb_path

__all__ = ["THROUGHPUT_LAW", "THROUGHPUT_OBJECTS", "THROUGHPUT_RADIUS", "object_throughput"]

#: The bundled mustard bottle and five YCB scans (none held out).
THROUGHPUT_OBJECTS = ("mustard_bottle", "002_master_chef_can", "003_cracker_box", "005_tomato_soup_can",
                      "022_windex_bottle", "025_mug")
THROUGHPUT_RADIUS = 0.01
THROUGHPUT_LAW = "exact"
_FREE_BATCH = 10  # as mesh-grasp refine (TRIAL_BATCH)


def _load(name: str) -> tuple[Any, float, bool]:
    """(surface, seconds, whether the table cache already held this object)."""
    before = set(cache_directory().glob("*.npz")) if cache_directory().exists() else set()
    begin = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # repair notes of the raw scans
        surface = load_surface(name if name in bundled_meshes() else str(ycb_path(name)), THROUGHPUT_RADIUS)
    seconds = time.perf_counter() - begin
    after = set(cache_directory().glob("*.npz")) if cache_directory().exists() else set()
    return surface, seconds, after == before and bool(after)


def _summary(results: list[Any], refine_seconds: float, cpu_seconds: float, setup_seconds: float,
             load_seconds: float) -> dict[str, Any]:
    trials = len(results)
    judged = [result for result in results if result.closure is not None]
    return {
        "trials": trials,
        "converged": int(sum(result.converged for result in results)),
        "converged_fraction": float(np.mean([result.converged for result in results])),
        "force_closure": int(sum(bool(result.closure.is_force_closure) for result in judged)),
        "closure_judged": len(judged),
        "median_steps": float(np.median([result.steps for result in results])),
        "refine_seconds": refine_seconds,
        "refine_cpu_seconds": cpu_seconds,
        "grasps_per_second": trials / refine_seconds,
        "grasps_per_cpu_second": trials / cpu_seconds if cpu_seconds > 0 else float("nan"),
        "start_seconds": setup_seconds,
        "grasps_per_second_with_load": trials / (refine_seconds + setup_seconds + load_seconds),
    }


def _free(surface: Any, trials: int, load_seconds: float) -> dict[str, Any]:
    begin = time.perf_counter()
    starts = free_contact_starts(surface, trials, 2, 0)
    setup = time.perf_counter() - begin
    results: list[Any] = []
    wall, cpu = time.perf_counter(), time.process_time()
    for first in range(0, trials, _FREE_BATCH):
        results += refine_batch(surface, starts[first: first + _FREE_BATCH], THROUGHPUT_LAW)
    return _summary(results, time.perf_counter() - wall, time.process_time() - cpu, setup, load_seconds)


def _gripper(surface: Any, trials: int, load_seconds: float) -> dict[str, Any]:
    begin = time.perf_counter()
    hand = TwoFingerGripper(fingertip_radius=THROUGHPUT_RADIUS)
    table = object_base_height(surface)
    starts = clear_gripper_starts(surface, hand, trials, 0, table_height=table)
    limits = default_limits(hand, surface, table_height=table)
    setup = time.perf_counter() - begin
    wall, cpu = time.perf_counter(), time.process_time()
    results = [refine(surface, start, THROUGHPUT_LAW, hand=hand, limits=limits, restart_seed=index)
               for index, start in enumerate(starts)]
    return _summary(results, time.perf_counter() - wall, time.process_time() - cpu, setup, load_seconds)


def object_throughput(name: str, free_trials: int, gripper_trials: int) -> dict[str, Any]:
    """Load ``name``, then the free-contact and gripper rows of the module docstring.

    Raises:
        InvalidInputError: an empty or held-out name, trial counts not within [1, MAX_TRIALS] (free) and
            [0, MAX_TRIALS] (gripper), checked before the mesh is loaded.
        MeshError: no such bundled mesh or scan.
    """
    as_name(name, "name")
    free_trials = as_trials(free_trials, "free_trials", low=1)
    gripper_trials = as_trials(gripper_trials, "gripper_trials")
    surface, load_seconds, warm = _load(name)
    return {
        "object": name,
        "faces": int(len(surface.mesh.faces)),
        "load_seconds": load_seconds,
        "table_cache_warm": warm,
        "free": _free(surface, free_trials, load_seconds),
        "gripper": _gripper(surface, gripper_trials, load_seconds) if gripper_trials else None,
    }
