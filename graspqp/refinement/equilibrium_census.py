r"""Equilibrium census: which frictionless two-contact equilibria of an object a gripper on a table can hold.

:func:`~graspqp.refinement.antipodal_pairs.antipodal_pairs` samples pairs that are antipodal
within θ = 0.05 rad; on a scan a true equilibrium (‖f‖ ≤ tol, ‖m‖/L ≤ tol of eqs. 2–3) is
rarer than that and may sit where a pair search seldom draws (a narrow band of a side wall,
a crease). The census asks the free contacts instead, which converge on every scan of the
benchmark: from N starts (fingertip centre x₁ drawn on S_ρ above the table reach, x₂ its
antipodal shot, :func:`~graspqp.refinement.escapes.antipodal_shot`) the free refinement
(law "exact", the default step rule and escapes, ``max_steps``) finds equilibria
(x₁*, x₂*). Each converged one is classified, in this order, as

    below the table:   min zᵢ* < z_t + ρ + d_safe(fingertip)     (a fingertip sphere would cut the table)
    outside aperture:  ‖x₂* − x₁*‖ ∉ [a_min, a_max]              (the joint range itself, no margin)
    not placeable:     no spin of the palm about x₁*x₂* is clear (slack < 0,
                       :func:`~graspqp.refinement.antipodal_pairs.clearest_spin`)
    reachable:         otherwise.

The object admits a reachable equilibrium (as far as the census saw) when one is reachable;
:meth:`EquilibriumCensus.reason` says in words why none was, with the numbers (the highest
lowest fingertip centre of the equilibria found against the table reach, their aperture
range against the hand's). Like the pair search this is a search, not a proof: "none
reachable" reads "none among the equilibria N free refinements converged to".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import MAX_BATCH, MAX_STEPS, as_count
from ..surfaces.base import Surface
from .antipodal_pairs import check_pair_hand, clearest_spin, lowest_fingertip_centre
from .escapes import antipodal_shot
from .loop import DEFAULT_MAX_STEPS
from .starts import Seed

__all__ = ["CENSUS_STARTS", "EquilibriumCensus", "equilibrium_census"]

Array = NDArray[np.float64]

#: N: free refinements per census.
CENSUS_STARTS = 30
#: Points drawn per wanted start before the census gives up on the table's height.
_DRAWS_PER_START = 50


@dataclass(frozen=True)
class EquilibriumCensus:
    """What :func:`equilibrium_census` found (module docstring).

    Attributes:
        starts: free refinements run.
        converged: of those, converged to an equilibrium.
        below_table, outside_aperture, not_placeable, reachable: the converged ones by class.
        highest_low_centre: max over those below the table of min zᵢ* − z_t (m; None without any).
        table_reach: ρ + d_safe(fingertip), the lowest fingertip centre above the table (m; None without a table).
        apertures: (min, max) of ‖x₂* − x₁*‖ over the converged above the table (m; None without any).
        aperture_range: the hand's (a_min, a_max) (m).
        pairs: (r, 2, 3) the reachable equilibria's fingertip centres; configurations: (r, n) their clear placements.
    """

    starts: int
    converged: int
    below_table: int
    outside_aperture: int
    not_placeable: int
    reachable: int
    highest_low_centre: float | None
    table_reach: float | None
    apertures: tuple[float, float] | None
    aperture_range: tuple[float, float]
    pairs: Array
    configurations: Array

    def reason(self) -> str:
        """Why no equilibrium is reachable, in words with the numbers ("" when one is)."""
        if self.reachable:
            return ""
        if not self.converged:
            return f"none of {self.starts} free refinements converged"
        parts = [f"{self.converged} equilibria from {self.starts} free refinements"]
        if self.below_table and self.table_reach is not None:
            parts.append(f"{self.below_table} with a fingertip centre below the table reach (highest lowest centre "
                         f"{1e3 * self.highest_low_centre:.1f} mm < {1e3 * self.table_reach:.1f} mm above the table)")
        if self.outside_aperture and self.apertures is not None:
            low, high = self.aperture_range
            parts.append(f"{self.outside_aperture} outside the aperture range (apertures {1e3 * self.apertures[0]:.1f}–"
                         f"{1e3 * self.apertures[1]:.1f} mm, the hand's {1e3 * low:.0f}–{1e3 * high:.0f} mm)")
        if self.not_placeable:
            parts.append(f"{self.not_placeable} with no clear placement of the hand")
        return ": ".join([parts[0], "; ".join(parts[1:])]) if len(parts) > 1 else parts[0]

    def as_dict(self) -> dict[str, Any]:
        """The counts and the reason, for a JSON report."""
        return {"starts": self.starts, "converged": self.converged, "below_table": self.below_table,
                "outside_aperture": self.outside_aperture, "not_placeable": self.not_placeable,
                "reachable": self.reachable, "highest_low_centre": self.highest_low_centre,
                "table_reach": self.table_reach, "apertures": None if self.apertures is None else list(self.apertures),
                "reason": self.reason()}


def _census_starts(surface: Surface, lowest: float, count: int, rng: np.random.Generator) -> Array:
    """(≤ count, 2, 3): x₁ drawn on S_ρ at or above ``lowest``, x₂ its antipodal shot (module docstring)."""
    starts: list[Array] = []
    for _ in range(_DRAWS_PER_START * count):
        if len(starts) == count:
            break
        first = surface.sample(1, rng=rng)[0]
        if first[2] < lowest:
            continue
        second = antipodal_shot(surface, first, -surface.query(first[None]).normal[0])
        if float(np.linalg.norm(second - first)) > 1e-9:
            starts.append(np.stack([first, second]))
    return np.array(starts).reshape(-1, 2, 3)


def equilibrium_census(
    surface: Surface, hand: Any, table_height: float | None = None, starts: int = CENSUS_STARTS, seed: Seed = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
) -> EquilibriumCensus:
    """The free contacts' equilibria of ``surface`` from ``starts`` seeded starts, classified for ``hand`` (module docstring).

    Raises:
        InvalidInputError: not a Surface, not a two-finger hand, a bad count or height.
    """
    from ..limits import CollisionLimit, ObjectObstacle, TablePlane
    from .api import refine_batch

    table_height = check_pair_hand(surface, hand, table_height)
    starts = as_count(starts, "starts", high=MAX_BATCH)
    max_steps = as_count(max_steps, "max_steps", high=MAX_STEPS)
    lowest = lowest_fingertip_centre(hand, table_height, margin=0.0)
    initial = _census_starts(surface, lowest, starts, np.random.default_rng(seed))
    results = refine_batch(surface, initial, "exact", max_steps=max_steps, closure=None) if len(initial) else []
    converged = [result.points for result in results if result.converged]
    watcher = CollisionLimit([ObjectObstacle(surface)] + ([] if table_height is None else [TablePlane(table_height)]))
    low, high = hand.aperture_range
    counts = {"below_table": 0, "outside_aperture": 0, "not_placeable": 0}
    above: list[float] = []
    below: list[float] = []
    pairs: list[Array] = []
    configurations: list[Array] = []
    for points in converged:
        aperture = float(np.linalg.norm(points[1] - points[0]))
        if points[:, 2].min() < lowest:
            counts["below_table"] += 1
            below.append(float(points[:, 2].min()))
            continue
        above.append(aperture)
        if not low <= aperture <= high:
            counts["outside_aperture"] += 1
            continue
        q, slack = clearest_spin(hand, watcher, points[0], points[1], upward=table_height is not None)
        if q is None or slack < 0.0:
            counts["not_placeable"] += 1
            continue
        pairs.append(points)
        configurations.append(q)
    base = 0.0 if table_height is None else table_height
    return EquilibriumCensus(
        starts=len(initial), converged=len(converged), reachable=len(pairs), **counts,
        highest_low_centre=max(below) - base if below else None,
        table_reach=None if table_height is None else float(lowest - table_height),
        apertures=(min(above), max(above)) if above else None, aperture_range=(float(low), float(high)),
        pairs=np.array(pairs).reshape(-1, 2, 3), configurations=np.array(configurations).reshape(-1, hand.dof),
    )
