"""Fingertips in creases and pockets of the offset surface, as the loop meets them.

The geometry is :mod:`graspqp.surfaces.creases`; this module decides, per iteration, which
contacts to examine (:class:`SheetMemory`), whether a grasp is in generalized equilibrium with
its held contacts, and how a held contact slides along its crease (:class:`Sliding`, Filippov
sliding: the law evaluated with the chosen normal and the crease frame).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..laws import Law
from ..residuals import Residuals, compute_residuals
from ..surfaces.base import Surface, tangent_frame_unchecked as tangent_frame
from ..surfaces.creases import crease_frames, pocket_equilibrium
from .trace import Iterate, merge_residuals, take_residuals

__all__ = ["FREE_CREASE_CONTACTS", "FREE_SHEET_TOUCH", "HAND_SHEET_TOUCH", "SheetMemory", "Sliding"]

Array = NDArray[np.float64]

#: How near (times L) a second face must be for a free fingertip to touch it (a crease or pocket):
#: a tenth of the contact tolerance (0.01 L). On a scan's micro-concavities the second face is
#: 1–50 µm away (012_strawberry, L = 30 mm); at 2e-4 L (6 µm) most such fingertips were on one
#: sheet, held nowhere, and chattered: 012_strawberry exact 5/10 → 10/10, approximate 8/10 → 9/10
#: converged; 015_peach and 018_plum 8/10 → 10/10 for both laws.
FREE_SHEET_TOUCH = 1e-3
#: The same for a hand's fingertips (unchanged: the hand's crease treatment is tuned with its limits).
HAND_SHEET_TOUCH = 2e-4
#: Free-contact grasps with more contacts than this hold none in creases or pockets (their
#: crossings are still counted as rough motion). Three free contacts on a scan are held almost
#: everywhere (a second sheet within 1e-3 L under most points of a scan's tessellation): on
#: 10 settled starts per mesh (seed 0, 800 steps, 12 escapes) the held contacts sat in pockets,
#: where they stay put, until the law's displacement was zero (a stall, then an escape, 12 times):
#: 0/10 converged on the bundled bleach_cleanser with holding, 9/10 without; mustard_bottle 2 → 7, mug 1 → 4,
#: cracker box 3 → 4, towel roll 10 → 10. Converged then means the plain residuals ‖f‖, ‖m‖/L
#: ≤ tol, stricter than a crease's generalized equilibrium. Two contacts keep their tuning.
FREE_CREASE_CONTACTS = 2


class Sliding:
    """The law's direction for grasps with a fingertip held in a crease (Filippov sliding).

    The law is evaluated on residuals where each held contact has its chosen normal
    (:func:`graspqp.surfaces.creases.pocket_equilibrium`) and the crease frame
    (:func:`graspqp.surfaces.creases.crease_frames`, t₁ = ê the crease line, K = 0); a held
    contact then moves along ê only (in a pocket of three or more sheets it stays put).
    Other grasps and contacts keep the law's ordinary displacement.
    """

    def __init__(self, mask: NDArray[np.bool_], normals: Array, t1: Array, t2: Array, length_scale: float) -> None:
        self.mask, self.normals, self.t1, self.t2, self.length_scale = mask, normals, t1, t2, length_scale

    @classmethod
    def empty(cls, batch: int, count: int, length_scale: float) -> "Sliding":
        zeros = np.zeros((batch, count, 3))
        return cls(np.zeros((batch, count), dtype=bool), zeros.copy(), zeros.copy(), zeros.copy(), length_scale)

    def hold(self, row: int, contact: int, normal: Array, support: Array) -> None:
        """Hold contact ``contact`` of grasp ``row`` at its chosen ``normal`` against the (p, 3) ``support`` sheets."""
        self.mask[row, contact] = True
        self.normals[row, contact] = normal
        if support.shape[0] == 2:
            line, across, _ = crease_frames(normal[None], support[:1], support[1:2])
            self.t1[row, contact], self.t2[row, contact] = line[0], across[0]
        else:
            helper = tangent_frame(normal[None])
            self.t1[row, contact], self.t2[row, contact] = 0.0, helper[1][0]

    def take(self, rows: NDArray[np.bool_]) -> "Sliding":
        return Sliding(self.mask[rows], self.normals[rows], self.t1[rows], self.t2[rows], self.length_scale)

    def displacement(self, law: Law, residuals: Residuals) -> Array:
        """(b, k, 3) the law's u̇ as displacements (before h · L), held contacts sliding."""
        plain = law.displacement(residuals)
        grasps = np.flatnonzero(self.mask.any(axis=1))
        if not grasps.size:
            return plain
        rows = np.isin(np.arange(residuals.batch_size), grasps)
        sub = take_residuals(residuals, rows)
        held = self.mask[grasps][..., None]
        normals = np.where(held, self.normals[grasps], sub.normals)
        t1 = np.where(held, self.t1[grasps], sub.tangent1)
        t2 = np.where(held, self.t2[grasps], sub.tangent2)
        curvature = np.where(held[..., None], 0.0, sub.curvature)
        sliding = compute_residuals(sub.points, normals, t1, t2, curvature, self.length_scale)
        moved = law.restrict(rows).displacement(sliding)
        along = np.sum(moved * t1, axis=-1, keepdims=True) * t1
        plain[grasps] = np.where(held, along, moved)
        return plain


class SheetMemory:
    """Which fingertips may sit in a crease or pocket, and what they touch there.

    A contact is examined when it crossed a crease in the last ``reach`` iterations
    (:func:`graspqp.surfaces.creases.crossed_crease`, free) or its grasp has gone ``idle``
    iterations without progress (the rule's ``since_mark``). Examining asks the surface what a
    fingertip centred there touches within ``sheet_touch`` (:meth:`graspqp.surfaces.Surface.touching`);
    two or more distinct normals make it a held contact. Free contacts (``free``) in grasps of
    more than :data:`FREE_CREASE_CONTACTS` are never held.
    """

    def __init__(self, batch: int, count: int, surface: Surface, sheet_touch: float, reach: int = 4,
                 idle: int = 20, free: bool = False) -> None:
        self.when = np.full((batch, count), -(10**9), dtype=np.int64)
        self.surface, self.radius, self.sheet_touch = surface, float(surface.fingertip_radius or 0.0), sheet_touch
        self.reach, self.idle = reach, idle
        self.holds = not free or count <= FREE_CREASE_CONTACTS

    def remember(self, active: NDArray[np.int64], crossed: NDArray[np.bool_], iteration: int) -> None:
        rows, contacts = np.nonzero(crossed)
        self.when[active[rows], contacts] = iteration

    def held(self, active: NDArray[np.int64], now: Iterate, iteration: int,
             since_mark: NDArray[np.int64]) -> dict[tuple[int, int], Array]:
        """{(row, contact): (p, 3) normals of what the fingertip touches} where p ≥ 2."""
        if self.radius <= 0.0 or not self.holds:
            return {}
        examine = (iteration - self.when[active] <= self.reach) | (since_mark[active] >= self.idle)[:, None]
        found = {}
        for row, contact in zip(*(a.tolist() for a in np.nonzero(examine))):
            _, normals = self.surface.touching(now.residuals.points[row, contact], self.sheet_touch)
            if normals.shape[0] >= 2:
                found[(row, contact)] = normals
        return found

    def equilibrium(self, now: Iterate, held: dict[tuple[int, int], Array], tol: float, length_scale: float,
                    touching: NDArray[np.bool_]) -> tuple[Iterate, NDArray[np.bool_], Sliding, dict[int, tuple[int, ...]]]:
        """(the iterate with the chosen normals and contacts x − ρ n̂ of grasps in generalized
        equilibrium, which rows those are, the sliding motion of the rest, {row: held contacts})."""
        r = now.residuals
        count = r.points.shape[1]
        done = np.zeros(r.points.shape[0], dtype=bool)
        sliding = Sliding.empty(r.points.shape[0], count, length_scale)
        normals, contacts, creased = r.normals.copy(), now.contacts.copy(), {}
        for row in sorted({row for row, _ in held}):
            cones = [held.get((row, i)) for i in range(count)]
            force, moment, chosen, support = pocket_equilibrium(r.points[row], r.normals[row], cones, length_scale)
            if force <= tol and moment <= tol and touching[row]:
                done[row] = True
                normals[row] = chosen
                contacts[row] = r.points[row] - self.radius * chosen
                creased[row] = tuple(i for i, cone in enumerate(cones) if cone is not None)
                continue
            for i, cone in enumerate(cones):
                if cone is not None and support[i] is not None and int(support[i].sum()) >= 2:
                    sliding.hold(row, i, chosen[i], cone[support[i]])
        if not np.any(done):
            return now, done, sliding, creased
        t1, t2 = tangent_frame(normals.reshape(-1, 3))
        fresh = compute_residuals(r.points, normals, t1.reshape(normals.shape), t2.reshape(normals.shape),
                                  r.curvature, length_scale)
        return (Iterate(now.state, merge_residuals(done, fresh, r), now.distance, contacts, now.feature), done,
                sliding, creased)
