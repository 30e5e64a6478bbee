r"""Collision rows that cannot bind: left out of the step QP, with the check that proves it.

A collision row of a point w of body b (:mod:`graspqp.limits.collision`) is

    −n̂ᵀ J_w Δq ≤ ξ (d − d_safe),      and      −n̂ᵀ J_w Δq ≤ ‖J_w Δq‖ ≤ r_b(Δq) := max_c ‖J_c Δq‖

over the corners c of the body (a box; a sphere's axis-aligned cube): J_w Δq is affine in w
for a rigid body, so its norm is convex in w and largest at a corner of a box holding every
witness point (pairs, corners, points on the box edges). Hence for a step Δq with

    r_b(Δq) < ξ (T_b − ε − d_safe)                                                 (1)

every row of body b with d ≥ T_b − ε holds strictly at Δq (ε = :data:`PRUNE_TOLERANCE`).

The pruned build (:meth:`CollisionLimit.compute_near`) asks a mesh obstacle for the rows
of body b below a threshold T_b only (on primitives and the table the rows cost less than the
reach that would prove them idle, so they are all kept) (:meth:`ObjectObstacle.rows_of` with ``near``): those are
rows of the full build, bit for bit, and every row of the full build left out has d ≥ T_b − ε
(its lower bound, from the broad phase, is ≥ T_b; ε covers FCL's accuracy on primitives). T_b
comes from a guess of the step, the QP's unconstrained step Δq₀ = −P⁻¹q:

    T_b = d_safe + (κ r_b(Δq₀) + r_min) / ξ      capped at the detection distance

(κ = :data:`GUESS_FACTOR`, r_min = :data:`MINIMUM_REACH`; a body whose T_b reaches the cap
is not pruned and not checked). The solution x of the pruned QP is then checked with (1)
(:meth:`RowPruning.holds`; :func:`graspqp.step.solve_step` also checks the relaxation's
phase-1 solution when rows were relaxed) and the step is rebuilt in full and solved again
when it fails. That is exact: the pruned QP drops rows of the full one, so it is a
relaxation of it; x satisfies the dropped rows by (1), so x is feasible for the full QP and
optimal for a relaxation of it, hence optimal for it, and P ≻ 0 makes that optimum unique
(likewise the relaxation's phase 1, strictly convex in (Δq, s), whose soft rows all have
d < d_safe < T_b and are kept). The dropped rows are inactive at x, so the binding labels
are those of the full QP.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from ..hands.base import Body

if TYPE_CHECKING:  # pragma: no cover
    from ..hands.base import Hand

__all__ = ["GUESS_FACTOR", "MINIMUM_REACH", "PRUNE_TOLERANCE", "RowPruning", "corner_jacobians"]

Array = NDArray[np.float64]

#: The thresholds allow κ times the guessed step's reach (the solution may move a body more
#: than the unconstrained step does, e.g. when a limit turns the hand in its null space).
GUESS_FACTOR = 2.0
#: ... plus this much (m), so that a guess of zero still leaves the rows of a small step.
MINIMUM_REACH = 5e-4
#: Rows left out are at least T_b less this (m) (FCL's accuracy on primitives; 1e-9 elsewhere).
PRUNE_TOLERANCE = 1e-6

_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
_AXES = np.tile(np.eye(3), (8, 1))


def _corners(body: Body) -> Array:
    """(8, 3) corners of a box, or of the world-axis-aligned cube around a sphere."""
    if body.shape == "sphere":
        return body.translation + float(body.size[0]) * _SIGNS
    return body.vertices()


def corner_jacobians(hand: "Hand", q: Array, bodies: Sequence[Body]) -> Array:
    """(B, 24, n): per body the rows of J_c for its 8 corners c (3 rows each), in one call
    of :meth:`~graspqp.hands.Hand.point_gradients` (rows e_kᵀ J_c, e_k the world axes)."""
    key = tuple(body.name for body in bodies)
    names, axes = _REPEATED.get(key, (None, None))
    if names is None:
        if len(_REPEATED) >= 64:  # many hands: start again rather than grow
            _REPEATED.clear()
        names, axes = _REPEATED[key] = ([name for name in key for _ in range(24)], np.tile(_AXES, (len(bodies), 1)))
    points = np.repeat(np.concatenate([_corners(body) for body in bodies]), 3, axis=0)
    return hand.point_gradients(q, names, points, axes).reshape(len(bodies), 24, -1)


#: Per tuple of body names: the 24 repeated names per body and the matching world axes.
_REPEATED: dict[tuple[str, ...], tuple[list[str], Array]] = {}


@dataclass(frozen=True)
class RowPruning:
    """The thresholds of a pruned build and the check (1) of the module docstring.

    Attributes:
        thresholds: {body name: T_b}, the rows' threshold of every body the obstacle watches
            (the detection distance for bodies not pruned).
        names: the pruned bodies (T_b below the detection distance).
        jacobians: (len(names), 24, n) their corner Jacobian rows.
        allowance: (len(names),) ξ (T_b − ε − d_safe): each body's largest reach that (1) allows.
    """

    thresholds: dict[str, float]
    names: tuple[str, ...]
    jacobians: Array
    allowance: Array

    @classmethod
    def around(cls, hand: "Hand", q: Array, bodies: Sequence[Body], guess: Array, margins: Mapping[str, float],
               gain: float, within: float) -> "RowPruning":
        """The thresholds T_b for ``bodies`` from the guessed step ``guess`` (module docstring).

        Args:
            margins: d_safe per body kind.
            gain: ξ.
            within: the detection distance (the cap).
        """
        if not bodies:
            return cls({}, (), np.zeros((0, 24, hand.dof)), np.zeros(0))
        jacobians = corner_jacobians(hand, q, bodies)
        reach = cls.reach_of(jacobians, guess)
        safety = np.array([margins[body.kind] for body in bodies])
        near = safety + (GUESS_FACTOR * reach + MINIMUM_REACH) / gain
        pruned = near < within
        thresholds = {body.name: float(t) if p else within for body, t, p in zip(bodies, near.tolist(), pruned.tolist())}
        allowance = gain * (near[pruned] - PRUNE_TOLERANCE - safety[pruned])
        names = tuple(body.name for body, p in zip(bodies, pruned.tolist()) if p)
        return cls(thresholds, names, jacobians[pruned], allowance)

    @staticmethod
    def reach_of(jacobians: Array, dq: Array) -> Array:
        """(B,) r_b(Δq) = max_c ‖J_c Δq‖ per body."""
        moves = (jacobians @ dq).reshape(jacobians.shape[0], 8, 3)
        return np.sqrt(np.max(np.einsum("bcj,bcj->bc", moves, moves), axis=1))

    @property
    def active(self) -> bool:
        """Whether any body was pruned (else the build is the full one and nothing is checked)."""
        return bool(self.names)

    def holds(self, dq: Array) -> bool:
        """Whether (1) holds at the step ``dq`` for every pruned body: then no row left out
        is active at ``dq`` (a relative 1e-12 and 1e-15 m of room for the rounding of r_b)."""
        if not self.names:
            return True
        moves = self.jacobians.reshape(-1, self.jacobians.shape[2]) @ dq  # (24 B,): one product
        squares = (moves * moves).reshape(-1, 3).sum(axis=1).reshape(len(self.names), 8).max(axis=1)
        return bool(np.all(np.sqrt(squares) * (1.0 + 1e-12) + 1e-15 < self.allowance))
