"""Starts for hands with any number of contacts: drop the hand around the object, let it settle.

Pairs placed by ``from_contacts`` (:mod:`graspqp.refinement.starts`) serve two-contact
hands; a three-contact hand needs its fingertips on the object at once. Each draw:

1. joints θ on the hand's closing path at t ~ U(t₀, t₁) (:attr:`ModelHand.closing_path`;
   default t₁ = 0.7, and 0.35 with a table: fingers opened wide to come down around it);
2. a random wrist rotation and the wrist placed so that the contacts' centroid is on the
   object's centroid plus a small random offset (N(0, (0.1 L)²) per axis). With a table the
   hand comes from above, as a Barrett hand grasps a standing object: the approach axis
   within :data:`APPROACH_CONE` of straight down, a uniformly random turn about it, and the
   contacts' centroid at N(0, (0.05 L)²) from the centroid across and a fraction
   U(:data:`GRASP_DEPTH`) of the object's height below its top, so the fingertips settle on
   its sides, not on its top (where a three-contact grasp cannot balance); the hand is
   then backed off along the approach axis in steps of :data:`BACK_OFF` until the palm
   clears the object (the fingers may still touch it: settling keeps them clear);
3. *settling*: up to :data:`SETTLE_STEPS` step QPs with no tangential motion (Δx*ᵢ = −dᵢ n̂ᵢ,
   the step QP's normal term alone) under the hand's joint, step and collision limits, so
   the fingertips move onto the offset surface while the palm and links keep clear;
4. kept when every contact ends within :data:`SETTLED_DISTANCE` · L of the surface and every
   body is clear (:func:`~graspqp.refinement.starts.clear_of_obstacles`).

Everything is drawn from ``numpy.random.default_rng(seed)`` in a fixed order.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError, NoSolutionFound
from ..geometry.rotation import log_so3
from .._validate import as_instance
from ..hands.base import Hand
from ..surfaces.base import Surface
from .starts import MAX_DRAWS_PER_START, START_MARGIN, clear_gripper_starts, clear_of_obstacles

__all__ = ["APPROACH_CONE", "BACK_OFF", "GRASP_DEPTH", "MAX_BACK_OFF", "SETTLED_DISTANCE", "SETTLE_STEPS", "back_off", "drive_fingertips", "hand_starts", "settle",
           "settled_starts"]

Array = NDArray[np.float64]

#: Step QPs per settling.
SETTLE_STEPS = 40
#: A settled contact is within this fraction of L from the surface.
SETTLED_DISTANCE = 0.02
#: Back-off step (m) along the approach axis, and the most it backs off (m).
BACK_OFF, MAX_BACK_OFF = 0.005, 0.25
#: With a table: the approach axis is at most this far from straight down (rad).
APPROACH_CONE = 0.3
#: With a table: the contacts' centroid this fraction of the object's height below its top.
GRASP_DEPTH = (0.15, 0.4)


def _random_rotation(rng: np.random.Generator) -> Array:
    """A uniformly random rotation."""
    matrix, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return matrix * np.sign(np.linalg.det(matrix))


def _rotation_from_above(rng: np.random.Generator) -> Array:
    """R = R_tilt R_z(ψ) diag(1, −1, −1): the approach axis R ẑ tilted from −ẑ by at most
    :data:`APPROACH_CONE` (area-uniform in the cap's disc) about a random horizontal axis,
    after a uniformly random turn ψ about the vertical."""
    from ..geometry.rotation import rotation_matrix

    turn = rng.uniform(0.0, 2.0 * np.pi)
    tilt = APPROACH_CONE * np.sqrt(rng.uniform())
    azimuth = rng.uniform(0.0, 2.0 * np.pi)
    tilted = rotation_matrix(np.array([np.cos(azimuth), np.sin(azimuth), 0.0]) * tilt)
    return tilted @ rotation_matrix(np.array([0.0, 0.0, turn])) @ np.diag([1.0, -1.0, -1.0])


def _contact_target(surface: Surface, rng: np.random.Generator, table_height: float | None) -> Array:
    """Where the contacts' centroid is put (module docstring, step 2)."""
    length = surface.characteristic_length
    if table_height is None:
        return surface.centroid + rng.normal(scale=0.1 * length, size=3)
    target = np.array(surface.centroid, dtype=np.float64)
    target[:2] += rng.normal(scale=0.05 * length, size=2)
    top = float(surface.bounds[1, 2]) - float(surface.fingertip_radius)  # S_ρ's bounds grow the object's by ρ
    target[2] = top - rng.uniform(*GRASP_DEPTH) * max(top - table_height, 0.0)
    return target


def back_off(hand: Any, obstacle: Any, q: Array, margin: float) -> Array:
    """q moved against its approach axis (R ẑ) until every palm body is ``margin`` from ``obstacle``."""
    from ..geometry.rotation import rotation_matrix

    approach = rotation_matrix(q[3:6])[:, 2]
    for _ in range(int(MAX_BACK_OFF / BACK_OFF)):
        palms = [body for body in hand.bodies(q) if body.kind == "palm"]
        if all(obstacle.approximate_distance(body) >= margin for body in palms):
            break
        q = q.copy()
        q[0:3] -= BACK_OFF * approach
    return q


def drive_fingertips(hand: Any, surface: Surface, q: Array, limits: list[Any], solver: Any, steps: int,
                     desired: Callable[[Array, Any], Array | None]) -> Array:
    """q after up to ``steps`` step QPs under ``limits``, each with the tangent displacement
    ``desired(x, query)`` of the fingertips x (``query`` = surface.query(x)); None stops (so does
    a step QP without a solution)."""
    from ..step import StepSettings, take_step

    settings = StepSettings()
    for _ in range(steps):
        x = hand.fingertips(q)
        query = surface.query(x)
        tangent = desired(x, query)
        if tangent is None:
            break
        try:
            outcome = take_step(hand, q, query.normal, query.distance, tangent, limits, settings, solver)
        except NoSolutionFound:
            break
        q = hand.integrate_unchecked(q, outcome.dq)
    return q


def settle(hand: Any, surface: Surface, q: Array, limits: list[Any], solver: Any) -> Array:
    """q after up to :data:`SETTLE_STEPS` normal-only step QPs (stops early once on the surface)."""
    tolerance = 1e-3 * surface.characteristic_length
    zero = np.zeros((hand.contact_count, 3))
    return drive_fingertips(hand, surface, q, limits, solver, SETTLE_STEPS,
                            lambda x, query: None if float(np.max(np.abs(query.distance))) < tolerance else zero)


def settled_starts(surface: Surface, hand: Any, count: int, seed: Any = 0, table_height: float | None = None,
                   margin: float = START_MARGIN, path: tuple[float, float] | None = None) -> Array:
    """(count, n) collision-free starts with every contact on ``surface`` (module docstring).

    Raises:
        InvalidInputError: fewer than ``count`` starts in :data:`MAX_DRAWS_PER_START` · count draws.
    """
    from ..limits import CollisionLimit, ObjectObstacle, TablePlane, default_limits
    from ..solvers import make_solver

    obstacles: list[Any] = [ObjectObstacle(surface)]
    if table_height is not None:
        obstacles.append(TablePlane(table_height))
    watcher = CollisionLimit(obstacles)
    clearance = watcher.safety_distance["palm"] + margin
    limits = default_limits(hand, surface, table_height=table_height)
    solver = make_solver(None)
    rng = np.random.default_rng(seed)
    opened, closed = hand.closing_path
    length = surface.characteristic_length
    if path is None:
        path = (0.0, 0.7) if table_height is None else (0.0, 0.35)
    starts: list[Array] = []
    for _ in range(MAX_DRAWS_PER_START * count):
        if len(starts) == count:
            break
        theta = opened + rng.uniform(*path) * (closed - opened)
        rotation = _random_rotation(rng) if table_height is None else _rotation_from_above(rng)
        local = hand.fingertips(np.concatenate([np.zeros(6), theta]))
        target = _contact_target(surface, rng, table_height)
        q = np.concatenate([target - rotation @ local.mean(axis=0), log_so3(rotation), theta])
        q = settle(hand, surface, back_off(hand, obstacles[0], q, clearance), limits, solver)
        on_surface = float(np.max(np.abs(surface.signed_distance(hand.fingertips(q))))) <= SETTLED_DISTANCE * length
        if on_surface and hand.within_bounds(q, tol=1e-9) and clear_of_obstacles(hand, watcher, q, margin, exact=False):
            starts.append(q)
    if len(starts) < count:
        raise InvalidInputError(
            f"found only {len(starts)} of {count} settled collision-free starts in {MAX_DRAWS_PER_START * count} draws; "
            "the object may not fit the hand, or the hand cannot reach it with every fingertip", "count")
    return np.stack(starts)


def hand_starts(surface: Surface, hand: Any, count: int, seed: Any = 0, table_height: float | None = None) -> Array:
    """(count, n) collision-free starts of any hand: fingertip pairs placed by ``from_contacts``
    (:func:`~graspqp.refinement.starts.clear_gripper_starts`) for a two-contact hand with an
    aperture range, else :func:`settled_starts`."""
    as_instance(surface, Surface, "surface")
    as_instance(hand, Hand, "hand")
    if hand.contact_count == 2 and hand.aperture_range is not None and hasattr(hand, "from_contacts"):
        return clear_gripper_starts(surface, hand, count, seed, table_height=table_height)
    return settled_starts(surface, hand, count, seed, table_height=table_height)
