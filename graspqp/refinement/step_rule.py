"""How far to go along the law's direction: the trust factor τ of each grasp.

The control laws (:mod:`graspqp.laws`) give a *direction* u̇ built from local measurements;
the refinement loop (:mod:`graspqp.refinement.loop`) turns it into the trial displacement

    Δx* = τ · h · L · u̇        (each contact capped at max_move · L before τ is applied)

and asks the rule whether to accept the queried trial. :class:`FixedStep` keeps τ = 1 and
accepts everything (the paper's rule, graspqp's default before issue 9; ``step_rule="fixed"``).
:class:`ProgressTrust` (``step_rule="trust"``, the default) is the rule below.

Why not backtracking on a merit function: on the ellipsoid of Experiment 1 the laws'
V = ½‖f‖² + ½‖m/L‖² rises in 32 / 82 / 175 of ~21,000 steps (exact / approximate /
switching, up to +57 % in one step), and a Pareto filter on (‖f‖, ‖m‖/L) stalls almost every
scan trial within 40 steps (the laws' direction often climbs both on a non-convex scan). The
laws need their climbs; what chatters on scans is the fixed step's amplitude, so τ is cut
only when the grasp stops making progress.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .._validate import as_positive
from ..errors import InvalidInputError, UnknownNameError

__all__ = ["STEP_RULES", "FixedStep", "ProgressTrust", "StepRule", "get_step_rule"]

Array = NDArray[np.float64]


@dataclass
class StepRule:
    """Base of the step rules: per grasp a trust factor τ (``scale``) and the decision on each trial.

    ``start(batch, tol)`` must be called before a run. ``creases`` says whether the loop
    treats creases of the offset surface (:mod:`graspqp.refinement.crease_contacts`);
    ``classifies`` whether a budget end is classified (oscillating, diverging, held_by_limit)
    rather than reported "max_steps" as before issue 9.
    """

    name: str = field(default="", init=False)
    creases: bool = field(default=False, init=False)
    classifies: bool = field(default=False, init=False)

    def start(self, batch: int, tol: float, unit: float = 1.0) -> None:
        """Reset the per-grasp state for a run of ``batch`` grasps with tolerance ``tol``;
        ``unit`` = h · L (m), the move per unit of the law's u̇ at τ = 1."""
        self.unit = unit
        self.scale = np.ones(batch)
        self.since_mark = np.zeros(batch, dtype=np.int64)

    def observe(self, indices: NDArray[np.int64], lengths: Array, points: Array) -> None:
        """Tell the rule the (b,) largest desired contact move and the (b, k, 3) current contacts."""

    def crossed(self, indices: NDArray[np.int64], crossed: NDArray[np.bool_]) -> None:
        """Tell the rule which of these grasps' accepted moves crossed a crease of the offset surface."""

    def decide(self, indices: NDArray[np.int64], current: Array, trial: Array,
               penetration: Array | None = None, trial_penetration: Array | None = None) -> NDArray[np.bool_]:
        """(b,) which trials to accept; updates τ of those grasps.

        Args:
            indices: (b,) the grasps' positions in the batch.
            current, trial: (b, 2) (‖f‖, ‖m‖/L) at the current iterate and at the trial.
            penetration, trial_penetration: (b,) depth of the deepest fingertip inside the
                object (m, ≥ 0), now and at the trial (None for free contacts).
        """
        return np.ones(indices.shape[0], dtype=bool)

    def rough(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """(b,) grasps whose motion since the last mark met non-smooth geometry (none by default)."""
        return np.zeros(indices.shape[0], dtype=bool)

    def stalled(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """(b,) grasps from which no step along the law is worth taking (none by default)."""
        return np.zeros(indices.shape[0], dtype=bool)

    def restart(self, index: int) -> None:
        """Start grasp ``index`` afresh (after an escape moved it)."""
        self.scale[index] = 1.0


@dataclass
class FixedStep(StepRule):
    """τ = 1 always and every trial accepted: the paper's fixed step (``step_rule="fixed"``).

    Exactly graspqp's loop before issue 9: no crease treatment, no escapes, and a spent budget
    is reported "max_steps" (statuses converged, max_steps, solver_failed, off_surface only).
    """

    def __post_init__(self) -> None:
        self.name = "fixed"


@dataclass
class ProgressTrust(StepRule):
    """Accept every trial (hands: unless it sinks a fingertip); shrink τ when progress stops.

    Progress is measured on Φ = max(‖f‖, ‖m‖/L), floored at ``floor`` · tol. A *mark* is set at
    the start and moved to Φ whenever Φ < (1 − ``improvement``) · mark. How long a grasp may go
    without a new mark depends on what its motion has met since the last one:

    * *rough* — an accepted move of the attempt (since the start or the last escape) crossed a
      crease of the offset surface (the normal turned more than a convex feature of S_ρ allows,
      :func:`graspqp.surfaces.creases.crossed_crease`); or, since the last mark, at least
      ``reversal_share`` of the accepted moves reversed the previous one (Δxₜ · Δxₜ₋₁ < 0 over
      the whole grasp: the step overshoots the local feature), or on at least half the
      iterations the law's move was below ``slow_ratio`` · h · L · Φ (a near-stationary point
      of the law that is not an equilibrium, e.g. a crawl on a scan's flat): after
      ``window`` iterations τ_progress ← ``shrink`` · τ_progress, so a chattering grasp
      (amplitude ∝ τ) is damped geometrically;
    * *smooth* — otherwise: the same after ``smooth_window`` iterations. A smooth flow whose Φ
      falls slowly (linear tails of three contacts on the ellipsoid: Φ halves within 429
      iterations in all of Experiment 1's runs, moves reversing in ≤ 1 % of any 100) keeps τ = 1
      and is never stalled, while a chattering one is caught as fast as before.

    τ_progress < ``min_scale`` (two shrinks) is *stalled*. A law displacement ≤ ``stationary``
    (m) while not converged — a stationary point of the law, e.g. both contacts on one face:
    f = 2n̂, Ĵ_fᵀf = 0, m = 0 — stalls at once, and so does a rough grasp that has gone
    ``oscillation_window`` iterations without a new mark while some contact travelled more than
    ``oscillation_ratio`` × its net displacement over them — a grasp of at most
    ``shaking_contacts`` (2) contacts: with three, such motion is the damped tail of a grasp whose
    equilibrium lies on the tight edge cylinders of S_ρ (a box admits one only with two contacts
    there, K = 1/ρ), which the rough window's τ shrink settles. Recorded, 10 settled starts of
    the Barrett-like hand's fingertips on the bundled cracker_box (seed 0, 800 steps): the shaking stall
    escaped grasps at Φ = 3e-3 and 4e-3, 4/10 converged; without it 6/10.

    Feasibility (hands): a trial leaving a fingertip deeper than ``max_penetration`` inside
    the object is rejected (unless the current iterate is deeper still and the trial strictly
    shallower; the loop exempts only steps restoring a limit violated by more than the bound),
    so every accepted iterate of a grasp that starts within it stays within it;
    τ_feasible halves and doubles back (≤ 1) with every accepted trial.

    Flat facets (free contacts): an accepted move that leaves ‖f‖ unchanged (|Δ‖f‖| ≤
    ``flat_change``: every contact stayed on a flat facet of the offset surface, its normal and
    so the law's force direction constant) while ‖m‖/L changed by more (the contacts did move:
    a trial that changes neither is a stationary point, not a facet) doubles τ_flat, up to
    ``max_flat``; any other move resets it to 1. On a flat facet K = 0 and the force law crawls
    at h · L · ‖f‖ per step however long the facet is (recorded: 002_master_chef_can, ‖f‖ =
    1.23e-3 for 1600 steps at 5.4 µm per step; a contact moving along an edge cylinder of S_ρ
    is as flat along its motion); the direction does not change until a contact
    reaches the facet's edge, so a longer step along it is the same path, taken faster (the
    merit Φ must not rise by more than ``flat_change`` either: ‖m‖/L may wobble below ‖f‖). Each
    contact's move stays capped at max_move · L. The ellipsoid's normals change with every move,
    so τ_flat = 1 there.

    τ = τ_progress · τ_feasible · τ_flat; only τ_progress counts for stalling.

    With the defaults no Experiment 1 run is rough (two contacts: Φ halves at least every 80
    iterations; three contacts: every ≤ 429, a smooth flow), so τ ≡ 1 there and the analytic
    runs are bit-identical to :class:`FixedStep` (checked in the tests); free contacts on a sphere
    or an ellipsoid still default to the fixed step, which runs compiled.
    """

    window: int = 100
    smooth_window: int = 500
    reversal_share: float = 0.1
    slow_ratio: float = 0.02
    oscillation_window: int = 80
    oscillation_ratio: float = 10.0
    improvement: float = 0.5
    shrink: float = 0.5
    floor: float = 0.1
    min_scale: float = 0.3
    stationary: float = 1e-12
    max_penetration: float = 5e-4
    max_flat: float = 64.0
    flat_change: float = 1e-12
    shaking_contacts: int = 2

    def __post_init__(self) -> None:
        self.name = "trust"
        self.creases = self.classifies = True
        for name in ("window", "smooth_window", "oscillation_window"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise InvalidInputError(f"{name} must be a positive integer, got {value!r}", name)
        for name in ("improvement", "shrink", "reversal_share"):
            if not 0.0 < getattr(self, name) < 1.0:
                raise InvalidInputError(f"{name} must be in (0, 1), got {getattr(self, name)!r}", name)
        as_positive(self.floor, "floor", allow_zero=True)
        as_positive(self.max_penetration, "max_penetration")

    @classmethod
    def for_hand(cls, max_steps: int) -> "ProgressTrust":
        """The rule for a hand: feasibility backtracking only, never stalled for lack of progress.

        A hand cannot escape, so stalling it early only loses trials a limit holds for a while
        (measured on the research branch: 1–3 of the 58 towel-roll trials).
        """
        return cls(window=max_steps + 1, smooth_window=max_steps + 1, oscillation_window=max_steps + 1, max_flat=1.0)

    def start(self, batch: int, tol: float, unit: float = 1.0) -> None:
        super().start(batch, tol, unit)
        self.mark = np.full(batch, np.inf)
        self.since = np.zeros(batch, dtype=np.int64)
        self.still = np.zeros(batch, dtype=bool)
        self.progress = np.ones(batch)
        self.feasible = np.ones(batch)
        self.flat = np.ones(batch)
        self.shaking = np.zeros(batch, dtype=bool)
        self.stale = np.zeros(batch, dtype=np.int64)
        self.track: Array | None = None
        self.phi_floor = self.floor * tol
        # Crease crossings since the attempt began; reversed moves, moves, and slow iterations
        # (law move < slow_ratio · h · L · Φ) since the last mark; Φ now; the last move.
        self.creased = np.zeros(batch, dtype=np.int64)
        self.reversed = np.zeros(batch, dtype=np.int64)
        self.moves = np.zeros(batch, dtype=np.int64)
        self.slow = np.zeros(batch, dtype=np.int64)
        self.phi = np.full(batch, np.inf)
        self.last_points: Array | None = None
        self.last_move: Array | None = None

    def observe(self, indices: NDArray[np.int64], lengths: Array, points: Array) -> None:
        self.still[indices] = lengths <= self.stationary
        phi = self.phi[indices]
        self.slow[indices] += np.isfinite(phi) & (lengths < self.slow_ratio * self.unit * phi)
        self._count_reversals(indices, points)
        span = self.oscillation_window + 1
        if self.track is None:
            self.track = np.full((self.scale.shape[0], span) + points.shape[1:], np.nan)
        self.track[indices, self.stale[indices] % span] = points
        self.stale[indices] += 1
        self.shaking[indices] = False
        rows = indices[(self.stale[indices] >= span) & (self.since_mark[indices] >= self.oscillation_window)]
        if not rows.size:
            return
        order = (np.arange(span)[None, :] + (self.stale[rows] % span)[:, None]) % span
        ring = self.track[rows[:, None], order]  # (r, span, k, 3), oldest first
        path = np.linalg.norm(np.diff(ring, axis=1), axis=-1).sum(axis=1)
        net = np.linalg.norm(ring[:, -1] - ring[:, 0], axis=-1)
        ratio = np.max(path / np.maximum(net, 1e-15), axis=1)
        self.shaking[rows] = (ratio > self.oscillation_ratio) & self.rough(rows) & (points.shape[1] <= self.shaking_contacts)

    def _count_reversals(self, indices: NDArray[np.int64], points: Array) -> None:
        """Count the accepted moves (whole grasp, (k·3,) vectors) and those that reverse the previous one."""
        flat = points.reshape(points.shape[0], -1)
        if self.last_points is None:
            self.last_points = np.full((self.scale.shape[0], flat.shape[1]), np.nan)
            self.last_move = np.zeros_like(self.last_points)
        move = flat - self.last_points[indices]
        moved = np.isfinite(move).all(axis=1) & (np.abs(np.nan_to_num(move)).max(axis=1) > 0.0)
        move = np.where(moved[:, None], move, 0.0)
        self.moves[indices] += moved
        self.reversed[indices] += moved & (np.sum(move * self.last_move[indices], axis=1) < 0.0)
        self.last_move[indices] = np.where(moved[:, None], move, self.last_move[indices])
        self.last_points[indices] = flat

    def crossed(self, indices, crossed):
        self.creased[indices] += crossed

    def rough(self, indices: NDArray[np.int64]) -> NDArray[np.bool_]:
        """(b,) whether the motion since the last mark met non-smooth geometry (see the class docstring)."""
        share = self.reversal_share * np.maximum(self.moves[indices], 1)
        slow = self.slow[indices] >= 0.5 * np.maximum(self.since_mark[indices], 1)
        return (self.creased[indices] > 0) | (self.reversed[indices] >= share) | slow

    def decide(self, indices, current, trial, penetration=None, trial_penetration=None):
        accept = np.ones(indices.shape[0], dtype=bool)
        if trial_penetration is not None and penetration is not None:
            # Strict: no accepted iterate has a fingertip deeper than max_penetration, unless the
            # grasp already was (a start inside the object) and the trial is strictly shallower.
            accept = (trial_penetration <= self.max_penetration) | (trial_penetration < penetration)
            # Backtrack on a sinking trial (its own factor, restored as trials pass again).
            self.feasible[indices] = np.where(accept, np.minimum(1.0, 2.0 * self.feasible[indices]),
                                              self.shrink * self.feasible[indices])
        phi = np.maximum(np.where(accept, np.max(trial, axis=1), np.max(current, axis=1)), self.phi_floor)
        improved = phi < (1.0 - self.improvement) * self.mark[indices]
        self.mark[indices] = np.where(improved, phi, self.mark[indices])
        self.since[indices] = np.where(improved, 0, self.since[indices] + 1)
        self.since_mark[indices] = np.where(improved, 0, self.since_mark[indices] + 1)
        self.phi[indices] = phi
        for counter in (self.reversed, self.moves, self.slow):
            counter[indices] = np.where(improved, 0, counter[indices])
        patience = np.where(self.rough(indices), self.window, self.smooth_window)
        tired = self.since[indices] >= patience
        self.progress[indices] = np.where(tired, self.shrink * self.progress[indices], self.progress[indices])
        self.since[indices] = np.where(tired, 0, self.since[indices])
        change = np.abs(trial - current)
        flat = accept & (change[:, 0] <= self.flat_change) & (change[:, 1] > self.flat_change) & (
            np.max(trial, axis=1) <= np.max(current, axis=1) + self.flat_change)
        self.flat[indices] = np.where(flat, np.minimum(self.max_flat, 2.0 * self.flat[indices]), 1.0)
        self.scale[indices] = self.progress[indices] * self.feasible[indices] * self.flat[indices]
        return accept

    def stalled(self, indices):
        return (self.progress[indices] < self.min_scale) | self.still[indices] | self.shaking[indices]

    def restart(self, index: int) -> None:
        super().restart(index)
        self.progress[index] = self.feasible[index] = self.flat[index] = 1.0
        self.mark[index] = np.inf
        self.since[index] = self.since_mark[index] = self.stale[index] = 0
        self.creased[index] = self.reversed[index] = self.moves[index] = self.slow[index] = 0
        self.phi[index] = np.inf
        if self.last_points is not None:
            self.last_points[index] = np.nan
            self.last_move[index] = 0.0
        self.still[index] = self.shaking[index] = False


STEP_RULES = {"fixed": FixedStep, "trust": ProgressTrust}


def get_step_rule(rule: StepRule | str, *, hand: bool = False, max_steps: int = 0) -> StepRule:
    """A fresh rule from a name ("fixed", "trust"; for a hand "trust" is
    :meth:`ProgressTrust.for_hand`) or the instance itself.

    Raises:
        UnknownNameError: another name.
    """
    if isinstance(rule, StepRule):
        return rule
    key = str(rule).lower()
    if key not in STEP_RULES:
        raise UnknownNameError("step rule", str(rule), STEP_RULES)
    if key == "trust" and hand:
        return ProgressTrust.for_hand(max_steps)
    return STEP_RULES[key]()
