r"""Restarts for a hand: a held or stalled trial is re-placed at a new start (an antipodal pair, or settled anew).

A hand cannot jump during execution, so the free contacts' escapes
(:mod:`graspqp.refinement.escapes`) never run on it. Where a refinement *starts* is a planning
choice, though: :func:`refine_hand_with_restarts` spends one trial's step budget T
(``max_steps``) on a sequence of attempts, each a :func:`~graspqp.refinement.refine_batch` run
of at most C iterations (``attempt_steps``, default 500) under the same limits:

1. attempt 0 starts from the trial's own start;
2. an attempt that ends ``converged`` (or ``off_surface``, ``solver_failed``) ends the trial.
   One that ends ``held_by_limit``, ``stalled``, ``oscillating`` or ``diverging`` without
   progress — Φ_end > ½ Φ(middle of the attempt), Φ = max(‖f‖, ‖m‖/L) — is *restarted* (at
   most R times, ``restarts``, default 3): the hand is re-placed, clear of the object and the
   table, at the next start of the *restart pool* (:func:`restart_pool`; restart j of trial b
   takes pool entry (b·R + j) mod P): for a two-contact hand with an aperture range (the
   gripper, the Barrett-like virtual-finger hand) a reachable antipodal pair
   (:func:`~graspqp.refinement.antipodal_pairs.antipodal_pairs`: n̂₂ = −n̂₁ and x₁ − x₂ ∥ n̂₁
   within 0.05 rad, in the aperture range, both fingertips above the table; seeded by
   ``seed``), for any other hand (three contacts) a settled start
   (:func:`~graspqp.refinement.model_starts.settled_starts`, the hand dropped around the object
   anew) drawn from the seed stream ``[seed, RESTART_STREAM]``, never one of the trial starts
   ``settled_starts(..., seed)`` draws, moved onto the free-contact equilibrium its
   fingertips converge to where the hand can be placed there clear of the object and the table
   (:func:`~graspqp.refinement.equilibrium_starts.equilibrium_starts`: IK, else driven under
   the limits).
   Any other attempt (``max_steps``: the attempt's budget ran out while it was making progress;
   a held one still making progress; one with no restart left) is *continued* from its last
   configuration, unless it took no step at all (it would stop there again): that ends the trial;
3. every attempt gets min(C, T − used) iterations, so the trial never takes more than T in all.

When the pool is empty (no reachable antipodal pair found, no settled start found), nothing is restarted: every
non-converged attempt is continued, so the trial gets its whole budget from its own start.

The returned :class:`~graspqp.refinement.RefineResult` joins the attempts: ``history``,
``trajectory`` and ``configuration`` run through every attempt in order; a restart counts as
one iteration (the re-placement, as a free-contact escape does) and is listed in
``outcome.escape_steps`` (so ``outcome.escapes`` counts the restarts); a continuation adds no
iteration. ``best`` is the best feasible grasp over all attempts (its ``step`` counted in the
joined run); ``status``, ``points`` … are the last attempt's. ``step_records`` has one entry
per iteration: a restart's entry is backend ``"restart"``, nothing binding, zero times.
Closure is judged once, on the joined result.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import MAX_RESTARTS, MAX_STEPS, as_count, as_instance, as_number
from ..errors import InvalidInputError
from ..hands.base import Hand
from ..limits.base import Limit
from ..surfaces.base import Surface
from .antipodal_pairs import antipodal_pairs, restartable
from .closure import ClosureSettings, evaluate_closure
from .loop import DEFAULT_MAX_STEPS
from .result import RefineResult, StepRecords

__all__ = ["DEFAULT_ATTEMPT_STEPS", "DEFAULT_HAND_RESTARTS", "OPEN", "RESTARTED", "RESTART_BACKEND", "RESTART_STREAM",
           "join_attempts", "refine_hand_with_restarts", "restart_pool"]

Array = NDArray[np.float64]

#: R: restarts per trial.
DEFAULT_HAND_RESTARTS = 3
#: C: iterations per attempt.
DEFAULT_ATTEMPT_STEPS = 500
#: Statuses that restart a trial from a new start (unless it was still making progress).
RESTARTED = frozenset({"held_by_limit", "stalled", "oscillating", "diverging"})
#: Statuses after which a trial goes on (restarted or continued) while budget is left.
OPEN = RESTARTED | {"max_steps"}
#: ``step_records.backend`` of a restart's iteration.
RESTART_BACKEND = "restart"
#: The second entry of the seed ``[seed, RESTART_STREAM]`` of a pool of settled restart starts.
RESTART_STREAM = 7919


def restart_pool(surface: Surface, hand: Hand, count: int, seed: int, table_height: float | None) -> Array:
    """(P, n) restart starts, P ≤ ``count`` (module docstring, rule 2): reachable antipodal pairs
    for a hand :func:`~graspqp.refinement.antipodal_pairs.restartable` places, else settled starts from the seed ``[seed, RESTART_STREAM]``
    placed on their free equilibria where the hand reaches them (P = 0 when ``count`` settled
    starts are not found)."""
    if restartable(hand):
        return antipodal_pairs(surface, hand, count, seed, table_height).configurations
    from .equilibrium_starts import equilibrium_starts

    try:
        return equilibrium_starts(surface, hand, count, [seed, RESTART_STREAM], table_height=table_height).configurations
    except InvalidInputError:  # too few settled starts in the draws: no restarts rather than a failed run
        return np.empty((0, hand.dof))


def _joined_records(records: Sequence[StepRecords], restarts: Sequence[bool]) -> StepRecords:
    """The attempts' StepRecords, one after the other, a placeholder entry before each restart."""
    binding: list[tuple[str, ...]] = []
    slack: list[dict[str, float]] = []
    backend: list[str] = []
    times: list[list[float]] = [[], [], []]
    fell_back: list[bool] = []
    problems: list[Any] = []
    for record, restarted in zip(records, restarts):
        if restarted:
            binding.append(())
            slack.append({})
            backend.append(RESTART_BACKEND)
            fell_back.append(False)
            for column in times:
                column.append(0.0)
        binding += record.binding
        slack += record.slack
        backend += record.backend
        fell_back += record.fell_back.tolist()
        for column, values in zip(times, (record.build_time, record.solve_time, record.check_time)):
            column += values.tolist()
        problems += record.problems
    last = records[-1]
    return replace(last, binding=tuple(binding), slack=tuple(slack), backend=tuple(backend),
                   fell_back=np.array(fell_back, dtype=bool), build_time=np.array(times[0]),
                   solve_time=np.array(times[1]), check_time=np.array(times[2]),
                   problems=tuple(problems) if len(problems) == len(backend) else ())


def join_attempts(attempts: Sequence[RefineResult], restarts: Sequence[bool]) -> RefineResult:
    """One RefineResult of a trial's attempts (module docstring); ``restarts[i]``: attempt i began
    at a new start (False: attempt 0, or a continuation of attempt i − 1)."""
    if len(attempts) == 1:
        return attempts[0]
    histories, trajectories, configurations = [], [], []
    offset, escape_steps, best = 0, [], None
    for attempt, restarted in zip(attempts, restarts):
        skip = 0 if restarted or not histories else 1  # a continuation's first row is the previous last
        if restarted:
            offset += 1
            escape_steps.append(offset)
        histories.append(attempt.history[skip:])
        trajectories.append(attempt.trajectory[skip:])
        configurations.append(attempt.configuration[skip:])
        if attempt.best is not None and (best is None or attempt.best.merit < best.merit):
            best = replace(attempt.best, step=attempt.best.step + offset)
        offset += attempt.steps
    last = attempts[-1]
    final = None if last.final is None else replace(last.final, step=last.final.step + offset - last.steps)
    outcome = replace(last.outcome, accepted_steps=sum(a.outcome.accepted_steps for a in attempts),
                      escape_steps=tuple(escape_steps))
    records = None
    if all(a.step_records is not None for a in attempts):
        records = _joined_records([a.step_records for a in attempts], restarts)
    return replace(last, steps=offset, history=np.concatenate(histories), trajectory=np.concatenate(trajectories),
                   configuration=np.concatenate(configurations), best=best, final=final, outcome=outcome,
                   step_records=records, closure=None, quality=None)


def _progressing(result: RefineResult) -> bool:
    """Φ fell by half over the attempt's second half: Φ_end ≤ ½ Φ(middle) (Φ = max(‖f‖, ‖m‖/L))."""
    merit = np.max(result.history, axis=1)
    return bool(merit[-1] <= 0.5 * merit[(merit.shape[0] - 1) // 2])


def _next_attempt(last: RefineResult, restarts_left: int, pool: Array, pick: int) -> tuple[Array, bool]:
    """(the next attempt's start, whether it is a restart) after ``last`` (module docstring, rule 2)."""
    if last.status in RESTARTED and restarts_left > 0 and len(pool) and not _progressing(last):
        return pool[pick % len(pool)], True
    return last.configuration[-1], False


def refine_hand_with_restarts(
    surface: Surface, initial: Array, law: Any = "approximate", *, hand: Any = None,
    limits: Sequence[Limit] | None = None, table_height: float | None = None, max_steps: int = DEFAULT_MAX_STEPS, restarts: int = DEFAULT_HAND_RESTARTS, seed: int = 0,
    attempt_steps: int = DEFAULT_ATTEMPT_STEPS, closure: ClosureSettings | None = ClosureSettings(), **options: Any,
) -> list[RefineResult]:
    """:func:`~graspqp.refinement.refine_batch` of (B, n) ``initial`` hand configurations, each trial
    restarted at most ``restarts`` times within ``max_steps`` (see the module docstring).

    ``hand``: any hand (required); ``limits``: None for
    :func:`graspqp.limits.default_limits` with the table; ``table_height``: the table's z (m)
    or None; ``options`` go to every attempt's refine_batch (``solver=``, ``tol=``, ...).

    Raises:
        InvalidInputError: not a Surface, no hand, a bad count or height, and
            whatever :func:`~graspqp.refinement.refine_batch` refuses.
    """
    from ..limits import default_limits
    from .api import refine_batch

    as_instance(surface, Surface, "surface")
    as_instance(hand, Hand, "hand")
    if table_height is not None:
        table_height = as_number(table_height, "table_height", low=-1e3, high=1e3, unit="m")
    if limits is None:
        limits = default_limits(hand, surface, table_height=table_height)
    restarts = as_count(restarts, "restarts", high=MAX_RESTARTS)
    max_steps = as_count(max_steps, "max_steps", high=MAX_STEPS)
    starts = np.atleast_2d(hand.check_configuration(initial, "initial"))
    batch = starts.shape[0]
    run = dict(hand=hand, limits=limits, closure=None, restarts=0, **options)
    chunk = max_steps if not restarts else min(max_steps, as_count(attempt_steps, "attempt_steps", low=1))
    attempts = [[result] for result in refine_batch(surface, starts, law, max_steps=chunk, **run)]
    anew_at = [[False] for _ in range(batch)]
    pool: Array | None = None
    while True:
        groups: dict[int, list[tuple[int, Array, bool]]] = {}
        for b in range(batch):
            last, used = attempts[b][-1], sum(a.steps for a in attempts[b]) + sum(anew_at[b])
            if last.status not in OPEN or used >= max_steps:
                continue
            if pool is None and last.status in RESTARTED:
                pool = restart_pool(surface, hand, restarts * batch, seed, table_height)
            left = restarts - sum(anew_at[b])
            q, anew = _next_attempt(last, left, pool if pool is not None else np.empty((0, 0)),
                                    b * restarts + restarts - left)
            budget = min(chunk, max_steps - used - anew)
            if budget > 0 and (anew or last.steps > 0):  # a continuation that cannot move would repeat forever
                groups.setdefault(budget, []).append((b, q, anew))
        if not groups:
            break
        for budget, members in groups.items():
            results = refine_batch(surface, np.stack([q for _, q, _ in members]), law, max_steps=budget, **run)
            for (b, _, anew), result in zip(members, results):
                attempts[b].append(result)
                anew_at[b].append(anew)
    joined = [join_attempts(a, r) for a, r in zip(attempts, anew_at)]
    if closure is not None:
        evaluate_closure(surface, joined, closure)
    return joined
