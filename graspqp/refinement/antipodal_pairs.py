r"""Reachable antipodal pairs: where a two-finger hand on a table can be in frictionless equilibrium.

Two frictionless point contacts x₁, x₂ with outward normals n̂₁, n̂₂ are in equilibrium
(f = 0 and m = 0 of eqs. 2–3, zero residuals of every law) exactly when

    n̂₂ = −n̂₁   and   (x₁ − x₂) ∥ n̂₁,

an *antipodal pair* of the fingertip-centre surface S_ρ. A two-finger hand with aperture
range [a_min, a_max] and a table at z = z_t can hold such a pair only if it is also

    reachable:  a_min + m_a ≤ ‖x₂ − x₁‖ ≤ a_max − m_a     (m_a = 5 mm, as the starts use)
                zᵢ ≥ z_t + ρ + d_safe(fingertip) + m      (both fingertip spheres clear of the table)
                some placement of the hand about the pair has every body clear of the object
                and the table: of the spins θⱼ = 2πj/S (j = 0 … S−1, S = 24) of the palm about
                the fingertip line, the one with the largest slack min_b (d_b − d_safe(b))
                (:func:`~graspqp.refinement.starts.clearance_slack`, measured on the convex
                pieces the collision limit sees: a lower bound) has slack ≥ ``margin``.

:func:`antipodal_pairs` searches for them by sampling: seeded points x₁ on S_ρ above the
table height, for each the far-side point x₂ where the line x₁ − t n̂₁ (t > 0) leaves the
surface (:func:`~graspqp.refinement.escapes.antipodal_shot`), kept when

    ∠(n̂₂, −n̂₁) ≤ θ   and   ∠(x₁ − x₂, n̂₁) ≤ θ      (θ = ``angle_tolerance``, default 0.05 rad)

and reachable as above. On a scan the pairs are exact only to θ; a pair within θ is a start
the law closes in a few steps when a true equilibrium lies nearby. :func:`reachable_equilibrium`
reports the search (how many samples, how many were near-antipodal, how many reachable): a
sampling search cannot prove that no pair exists, so a count of 0 reads "no reachable
equilibrium found in N samples", a statement about the search, not a theorem.

Everything is drawn from ``numpy.random.default_rng(seed)`` in a fixed order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import MAX_BATCH, as_count, as_instance, as_number
from ..errors import InvalidInputError
from ..hands.base import Hand
from ..surfaces.base import Surface
from .escapes import antipodal_shot
from .starts import START_MARGIN, Seed, clearance_slack, within_aperture

__all__ = ["restartable", "ANTIPODAL_TOLERANCE", "PLACEMENT_SPINS", "AntipodalSearch", "antipodal_pairs", "check_pair_hand",
           "clearest_spin",
           "lowest_fingertip_centre", "reachable_equilibrium"]

Array = NDArray[np.float64]

#: θ (rad): the largest angle between n̂₂ and −n̂₁ (and between the line and n̂₁) of a pair kept.
ANTIPODAL_TOLERANCE = 0.05
#: S: spins of the palm about the fingertip line tried per pair.
PLACEMENT_SPINS = 24


@dataclass(frozen=True)
class AntipodalSearch:
    """What :func:`antipodal_pairs` found.

    Attributes:
        samples: points x₁ drawn on S_ρ.
        above_table: of those, points whose fingertip sphere clears the table.
        antipodal: pairs within the angle tolerance (any aperture, any height of x₂).
        within_aperture: of those, pairs within the aperture range and x₂ above the table too.
        configurations: (p, n) clear hand placements, one per reachable pair found (p ≤ wanted).
        pairs: (p, 2, 3) their fingertip centres.
        angle_tolerance: θ (rad).
    """

    samples: int
    above_table: int
    antipodal: int
    within_aperture: int
    configurations: Array
    pairs: Array
    angle_tolerance: float

    @property
    def reachable(self) -> int:
        """Reachable pairs found (near-antipodal, in the aperture range, above the table, placed clear)."""
        return int(self.configurations.shape[0])

    def as_dict(self) -> dict[str, Any]:
        """The counts, for a JSON report."""
        return {"samples": self.samples, "above_table": self.above_table, "antipodal": self.antipodal,
                "within_aperture": self.within_aperture, "reachable": self.reachable,
                "angle_tolerance": self.angle_tolerance}


def lowest_fingertip_centre(hand: Any, table_height: float | None, margin: float = START_MARGIN) -> float:
    """z_t + ρ + d_safe(fingertip) + ``margin``: the lowest fingertip centre clear of the table (−∞ without one)."""
    from ..limits import DEFAULT_SAFETY_DISTANCE

    if table_height is None:
        return -np.inf
    return float(table_height + hand.fingertip_radius + DEFAULT_SAFETY_DISTANCE["fingertip"] + margin)


def _angle(a: Array, b: Array) -> float:
    cosine = float(np.dot(a, b) / max(float(np.linalg.norm(a) * np.linalg.norm(b)), 1e-300))
    return float(np.arccos(np.clip(cosine, -1.0, 1.0)))


def clearest_spin(hand: Any, watcher: Any, first: Array, second: Array, upward: bool,
                  spins: int = PLACEMENT_SPINS) -> tuple[Array | None, float]:
    """(q, slack): of the spins θⱼ = 2πj/S of the palm about the line first → second, the
    configuration with the largest clearance slack (module docstring); with a table
    (``upward``) only approaches that do not point up (palm not below the fingertips, ẑ_z ≤ 0)."""
    line = (second - first) / np.linalg.norm(second - first)
    helper = np.array([0.0, 0.0, 1.0]) if abs(line[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(line, helper)
    u /= np.linalg.norm(u)
    v = np.cross(line, u)
    best: tuple[Array | None, float] = (None, -np.inf)
    for angle in 2.0 * np.pi * np.arange(spins) / spins:
        approach = np.cos(angle) * u + np.sin(angle) * v
        if upward and approach[2] > 1e-9:
            continue
        q = hand.from_contacts(first, second, approach=approach)
        slack = clearance_slack(hand, watcher, q, exact=False)
        if slack > best[1]:
            best = (q, slack)
    return best


def restartable(hand: Any) -> bool:
    """Whether antipodal pairs can place ``hand``: a two-contact Hand with an aperture range and
    ``from_contacts`` (the gripper, a model hand's virtual finger), not three fingertips."""
    return (isinstance(hand, Hand) and hand.contact_count == 2 and hasattr(hand, "from_contacts")
            and getattr(hand, "aperture_range", None) is not None)


def check_pair_hand(surface: Any, hand: Any, table_height: Any) -> float | None:
    """A Surface, a two-finger Hand (:func:`restartable`) and a table height (None or m)."""
    as_instance(surface, Surface, "surface")
    as_instance(hand, Hand, "hand")
    if not restartable(hand):
        raise InvalidInputError(f"antipodal pairs need a two-finger hand (from_contacts, aperture_range), got "
                                f"{type(hand).__name__}", "hand")
    return None if table_height is None else as_number(table_height, "table_height", low=-1e3, high=1e3, unit="m")


def antipodal_pairs(
    surface: Surface, hand: Any, wanted: int, seed: Seed = 0, table_height: float | None = None,
    samples: int = 400, angle_tolerance: float = ANTIPODAL_TOLERANCE, margin: float = 0.0,
) -> AntipodalSearch:
    """Up to ``wanted`` reachable antipodal pairs of ``surface`` for ``hand``, placed clear (module docstring).

    Draws at most ``samples`` points; stops early once ``wanted`` pairs are placed. ``margin``
    (m) is the clearance beyond the safety distances a placement needs (0: the limits' own rows
    are met; the table test of the fingertips always keeps :data:`START_MARGIN`).

    Raises:
        InvalidInputError: not a Surface, not a two-finger Hand, a bad count, angle or height.
    """
    from ..limits import CollisionLimit, ObjectObstacle, TablePlane

    table_height = check_pair_hand(surface, hand, table_height)
    wanted = as_count(wanted, "wanted", high=MAX_BATCH)
    samples = as_count(samples, "samples", high=MAX_BATCH)
    angle_tolerance = as_number(angle_tolerance, "angle_tolerance", low=0.0, high=np.pi / 2, unit="rad")
    margin = as_number(margin, "margin", low=0.0, high=1.0, unit="m")
    rng = np.random.default_rng(seed)
    obstacles: list[Any] = [ObjectObstacle(surface)]
    if table_height is not None:
        obstacles.append(TablePlane(table_height))
    watcher = CollisionLimit(obstacles)
    lowest = lowest_fingertip_centre(hand, table_height)
    counts = {"samples": 0, "above_table": 0, "antipodal": 0, "within_aperture": 0}
    configurations: list[Array] = []
    pairs: list[Array] = []
    for _ in range(samples):
        if len(configurations) >= wanted:
            break
        first = surface.sample(1, rng=rng)[0]
        counts["samples"] += 1
        if first[2] < lowest:
            continue
        counts["above_table"] += 1
        normal = surface.query(first[None]).normal[0]
        second = antipodal_shot(surface, first, -normal)
        far_normal = surface.query(second[None]).normal[0]
        if (float(np.linalg.norm(second - first)) < 1e-9
                or _angle(far_normal, -normal) > angle_tolerance or _angle(first - second, normal) > angle_tolerance):
            continue
        counts["antipodal"] += 1
        if second[2] < lowest or not within_aperture(hand, first, second):
            continue
        counts["within_aperture"] += 1
        q, slack = clearest_spin(hand, watcher, first, second, upward=table_height is not None)
        if q is not None and slack >= margin:
            configurations.append(q)
            pairs.append(np.stack([first, second]))
    n = getattr(hand, "dof", 0)
    return AntipodalSearch(
        **counts, configurations=np.array(configurations).reshape(-1, n),
        pairs=np.array(pairs).reshape(-1, 2, 3), angle_tolerance=float(angle_tolerance),
    )


def reachable_equilibrium(surface: Surface, hand: Any, table_height: float | None = None, samples: int = 400,
                          seed: Seed = 0, angle_tolerance: float = ANTIPODAL_TOLERANCE) -> AntipodalSearch:
    """The feasibility check: is any frictionless equilibrium of ``surface`` reachable by ``hand``?

    :func:`antipodal_pairs` over all ``samples`` points (``result.reachable`` counts the reachable
    pairs placed clear). 0 means none was found in the samples drawn (see the module docstring:
    a search, not a proof).
    """
    return antipodal_pairs(surface, hand, samples, seed, table_height, samples, angle_tolerance)
