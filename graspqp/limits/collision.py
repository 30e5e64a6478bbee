"""Collision limits: velocity dampers that keep hand bodies clear of the object and the table.

For every pair j of a hand body and an obstacle closer than ``detection_distance``, with
d_j the signed distance (negative when penetrating), the row

    −∇d_j · Δq ≤ ξ (d_j − d_safe)                 label ``"collision:<body>/<obstacle>"``

lets the pair approach by at most the fraction ξ of its remaining margin per step, so
d_j tends to d_safe and (to first order) never below it. The gradient is
∇_q d_j = n̂ᵀ J_w(q): n̂ the unit direction from the obstacle's witness point to the
body's witness point w (the direction of increasing separation; for penetrating pairs
the witness points swap sides and n̂ = (w − o)/d keeps that meaning), J_w the Jacobian of
the body point w (:meth:`graspqp.hands.Hand.point_jacobian`). This is exact for convex
pairs with unique witness points (envelope theorem).

Distances come from the obstacles (re-exported here): :class:`TablePlane`
(:mod:`graspqp.limits.proximity`) and :class:`ObjectObstacle`
(:mod:`graspqp.limits.object_obstacle`, on the solids of :mod:`graspqp.geometry.solids` and
FCL). This module only makes the rows.

The limit is soft (``softenable``): when a pair is already closer than d_safe (h < 0) and
the step limits keep the hand from clearing it in one step, the step QP relaxes that row
by the least amount possible (:mod:`graspqp.step`) and reports it, instead of failing.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_positive
from ..errors import InvalidInputError
from ..hands.base import BODY_KINDS, Body
from .base import Constraint, Limit
from .object_obstacle import ObjectObstacle
from .proximity import Obstacle, Proximity, TablePlane
from .row_pruning import RowPruning

__all__ = [
    "Proximity",
    "Obstacle",
    "TablePlane",
    "ObjectObstacle",
    "CollisionLimit",
    "DEFAULT_SAFETY_DISTANCE",
]

Array = NDArray[np.float64]

#: d_safe per body kind (metres): the palm keeps 5 mm, links 2 mm, fingertips 1 mm (from
#: the table: the object itself is not watched for fingertips, which touch it by design).
DEFAULT_SAFETY_DISTANCE: dict[str, float] = {"palm": 0.005, "link": 0.002, "fingertip": 0.001}


class CollisionLimit(Limit):
    """Velocity dampers −∇d_j·Δq ≤ ξ (d_j − d_safe) for every watched (body, obstacle) pair
    closer than ``detection_distance`` (see the module docstring).

    Args:
        obstacles: :class:`Obstacle` instances (e.g. an :class:`ObjectObstacle` and a
            :class:`TablePlane`).
        gain: ξ in (0, 1].
        safety_distance: d_safe (m), one number or a mapping per body kind (default
            :data:`DEFAULT_SAFETY_DISTANCE`).
        detection_distance: pairs farther than this (m) give no row; must exceed every
            d_safe.
    """

    name = "collision"
    softenable = True

    def __init__(
        self,
        obstacles: Sequence[Obstacle],
        gain: float = 0.5,
        safety_distance: float | Mapping[str, float] | None = None,
        detection_distance: float = 0.03,
    ) -> None:
        if isinstance(obstacles, (str, bytes)) or not hasattr(obstacles, "__iter__"):
            raise InvalidInputError(f"obstacles must be a sequence of Obstacle instances, got {type(obstacles).__name__}",
                                    "obstacles")
        self.obstacles = tuple(obstacles)
        if not self.obstacles or not all(isinstance(o, Obstacle) for o in self.obstacles):
            raise InvalidInputError("obstacles must be a non-empty sequence of Obstacle instances", "obstacles")
        gain = as_positive(gain, "gain")
        if gain > 1.0:
            raise InvalidInputError(f"gain must be in (0, 1], got {gain!r}", "gain")
        self.gain = gain
        if safety_distance is None:
            margins = dict(DEFAULT_SAFETY_DISTANCE)
        elif isinstance(safety_distance, Mapping):
            margins = dict(DEFAULT_SAFETY_DISTANCE)
            for kind, value in safety_distance.items():
                if kind not in BODY_KINDS:
                    raise InvalidInputError(f"unknown body kind {kind!r} in safety_distance", "safety_distance")
                margins[kind] = as_positive(value, "safety_distance", allow_zero=True)
        else:
            value = as_positive(safety_distance, "safety_distance", allow_zero=True)
            margins = {kind: value for kind in BODY_KINDS}
        self.safety_distance = margins
        self.detection_distance = as_positive(detection_distance, "detection_distance")
        if self.detection_distance <= max(margins.values()):
            raise InvalidInputError(
                f"detection_distance ({self.detection_distance:g} m) must exceed every safety distance "
                f"({max(margins.values()):g} m)",
                "detection_distance",
            )
        self._needs_fingertips = any("fingertip" in o.watches for o in self.obstacles)
        self._row_labels: dict[str, str] = {}
        self._prunable_of: tuple[tuple[Obstacle, ...], tuple[bool, ...], frozenset[str]] | None = None

    def _prunable_flags(self) -> tuple[tuple[bool, ...], frozenset[str]]:
        """Per obstacle whether its rows may be pruned (:func:`_prunable`), and the body kinds
        those obstacles watch; made once per tuple of obstacles (an isinstance check against
        an ABC per body and step costs more than the rows' bookkeeping)."""
        cached = self._prunable_of
        if cached is None or cached[0] is not self.obstacles:
            flags = tuple(_prunable(obstacle) for obstacle in self.obstacles)
            kinds = frozenset(kind for obstacle, flag in zip(self.obstacles, flags) if flag for kind in obstacle.watches)
            cached = self._prunable_of = (self.obstacles, flags, kinds)
        return cached[1], cached[2]

    def proximities(self, hand, q: Array, within: float | None = None) -> list[tuple[Body, Proximity]]:
        """Every watched (body, proximity) closer than ``within`` (default the detection distance)."""
        limit = self.detection_distance if within is None else within
        bodies = hand.bodies(q, include_fingertips=self._needs_fingertips)
        per_obstacle = []
        for obstacle in self.obstacles:
            watched = [body for body in bodies if body.kind in obstacle.watches]
            per_obstacle.append(dict(zip((body.name for body in watched), obstacle.proximities_of(watched, limit))))
        found = []
        # Rows body by body, then obstacle by obstacle.
        for body in bodies:
            for rows in per_obstacle:
                found.extend((body, proximity) for proximity in rows.get(body.name, ()))
        return found

    def compute(self, hand, q: Array) -> Constraint:
        return self._rows(hand, q, hand.bodies(q, include_fingertips=self._needs_fingertips), None)

    def compute_near(self, hand, q: Array, step_guess: Array) -> Constraint:
        """The rows of :meth:`compute` that may bind for steps like ``step_guess``: per body
        watched by a mesh obstacle, the rows below its threshold T_b, with the
        :class:`~graspqp.limits.row_pruning.RowPruning` that checks a solved step in
        ``info["pruning"]`` when any body was pruned (see :mod:`graspqp.limits.row_pruning`).

        Only rows against meshes are left out: on primitives and the table the rows cost less
        than the reach that would prove them idle (measured on the towel roll)."""
        bodies = hand.bodies(q, include_fingertips=self._needs_fingertips)
        kinds = self._prunable_flags()[1]
        watched = [body for body in bodies if body.kind in kinds]
        if not watched:
            return self._rows(hand, q, bodies, None)
        pruning = RowPruning.around(hand, q, watched, step_guess, self.safety_distance, self.gain,
                                    self.detection_distance)
        return self._rows(hand, q, bodies, pruning if pruning.active else None)

    def _rows(self, hand, q: Array, bodies, pruning: RowPruning | None) -> Constraint:
        """The rows of ``bodies`` (all of them without ``pruning``), body by body, then obstacle by obstacle."""
        per_obstacle = []
        for obstacle, prunable in zip(self.obstacles, self._prunable_flags()[0]):
            watched = [body for body in bodies if body.kind in obstacle.watches]
            if pruning is not None and prunable:
                near = [pruning.thresholds[body.name] for body in watched]
                found = obstacle.rows_of(watched, self.detection_distance, near)
            else:
                found = obstacle.rows_of(watched, self.detection_distance)
            per_obstacle.append(dict(zip((body.name for body in watched), found)))
        blocks, names, margins, counts = [], [], [], []
        for body in bodies:
            for rows in per_obstacle:
                block = rows.get(body.name)
                if block is not None and len(block):
                    blocks.append(block)
                    names.extend([body.name] * len(block))
                    margins.append(self.safety_distance[body.kind])
                    counts.append(len(block))
        info: dict = {"distances": {}} if pruning is None else {"distances": {}, "pruning": pruning}
        if not blocks:
            return Constraint.trusted(np.zeros((0, hand.dof)), np.zeros(0), (), np.zeros(0, dtype=bool), info)
        distance = np.concatenate([block.distance for block in blocks])
        points = np.concatenate([block.point for block in blocks])
        normals = np.concatenate([block.normal for block in blocks])
        known = self._row_labels.get  # the same few labels recur every step: a lookup, not a call
        labels = tuple([known(label) or self._row_label(label) for block in blocks for label in block.labels])
        gradients = hand.point_gradients(q, names, points, normals)
        info["distances"] = dict(zip(labels, distance.tolist()))
        return Constraint.trusted(-gradients, self.gain * (distance - np.repeat(margins, counts)), labels,
                                  np.ones(len(labels), dtype=bool), info)

    def _row_label(self, label: str) -> str:
        """``"collision:<label>"``, made once per label (the same few recur every step)."""
        row = self._row_labels.get(label)
        if row is None:
            row = self._row_labels[label] = f"collision:{label}"
        return row

    def clearances(self, hand, q: ArrayLike, exact: bool = True) -> dict[str, float]:
        """Signed distance of every watched (body, obstacle) pair at q, however far.

        Args:
            exact: use :meth:`Obstacle.distance` (the mesh itself) rather than the convex
                pieces the limit linearizes.
        """
        q = hand.check_configuration(q)
        result = {}
        for body in hand.bodies(q, include_fingertips=self._needs_fingertips):
            for obstacle in self.obstacles:
                if body.kind in obstacle.watches:
                    if exact or not isinstance(obstacle, ObjectObstacle):
                        value = obstacle.distance(body)
                    else:
                        value = obstacle.approximate_distance(body)
                    result[f"{body.name}/{obstacle.name}"] = value
        return result

    def __repr__(self) -> str:
        return (
            f"CollisionLimit({list(self.obstacles)}, gain={self.gain:g}, "
            f"detection_distance={self.detection_distance:g})"
        )


def _prunable(obstacle: Obstacle) -> bool:
    """Whether the rows against ``obstacle`` may be left out below a threshold (a mesh object)."""
    return isinstance(obstacle, ObjectObstacle) and obstacle.kind == "mesh"
