"""The limit family: each limit turns a hand configuration into linear rows on the step.

A :class:`Limit` looks at a hand at configuration q and returns a :class:`Constraint`,
the rows

    G Δq ≤ h

on the step Δq (tangent coordinates of the hand, see :class:`graspqp.hands.Hand`), each
row with a label ``"<group>:<detail>"`` (``"joint:aperture:max"``, ``"collision:palm/
object"``...) so the step QP can report which limit was binding, by name and by group.

Feasibility contract: every limit's rows are satisfied by Δq = 0 whenever the current
configuration satisfies the limit itself (h ≥ 0 then). *Hard* limits (joint and step
limits) go further and clip their rows so that Δq = 0 is always feasible; *soft* limits
(``softenable``: aperture, collision) can have rows with h < 0 when the hand is already in
violation, and only those rows can make the step QP infeasible, so only those are relaxed
(by the least amount possible, :func:`graspqp.step.build_relaxation`).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import as_float_array
from ..errors import InvalidInputError

if TYPE_CHECKING:  # pragma: no cover
    from ..hands.base import Hand

__all__ = ["Box", "Constraint", "Limit"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Constraint:
    """Rows G Δq ≤ h with one label per row.

    Attributes:
        G: (m, n) row matrix.
        h: (m,) right-hand sides.
        labels: (m,) row names, ``"<group>:<detail>"``.
        softenable: (m,) whether each row may be relaxed when it cannot be met.
        info: limit-specific values behind the rows (e.g. ``{"distances": {...}}``).
    """

    G: Array
    h: Array
    labels: tuple[str, ...]
    softenable: NDArray[np.bool_] = field(default=None)  # type: ignore[assignment]
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.labels, (str, bytes)) or not hasattr(self.labels, "__len__"):
            raise InvalidInputError(f"labels must be a sequence of row names, got {type(self.labels).__name__}", "labels")
        G = as_float_array(self.G, "G")
        h = as_float_array(self.h, "h").reshape(-1)
        if G.ndim != 2 or G.shape[0] != h.shape[0] or len(self.labels) != h.shape[0]:
            raise InvalidInputError(
                f"a constraint needs G (m, n), h (m,) and m labels; got G {G.shape}, h {h.shape}, "
                f"{len(self.labels)} labels",
                "G",
            )
        soft = np.zeros(h.shape[0], dtype=bool) if self.softenable is None else np.asarray(self.softenable, dtype=bool)
        if soft.shape != h.shape:
            raise InvalidInputError(f"softenable must have shape {h.shape}, got {soft.shape}", "softenable")
        object.__setattr__(self, "G", G)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "labels", tuple(self.labels))
        object.__setattr__(self, "softenable", soft)

    @classmethod
    def trusted(cls, G: Array, h: Array, labels: tuple[str, ...], softenable: NDArray[np.bool_],
                info: dict[str, Any]) -> "Constraint":
        """The same constraint as the constructor, without its conversions and shape checks:
        only for arrays a limit built itself (float64 G (m, n), h (m,), bool softenable (m,),
        a tuple of m labels), once per step."""
        self = object.__new__(cls)
        for name, value in (("G", G), ("h", h), ("labels", labels), ("softenable", softenable), ("info", info)):
            object.__setattr__(self, name, value)
        return self

    @property
    def rows(self) -> int:
        """m, the number of rows."""
        return int(self.h.shape[0])

    @classmethod
    def empty(cls, dof: int) -> "Constraint":
        """No rows, for n = ``dof`` variables (one read-only instance per n: a step without
        rows asks for it every time)."""
        empty = _EMPTY.get(dof)
        if empty is None:
            empty = _EMPTY[dof] = cls(np.zeros((0, dof)), np.zeros(0), ())
            for array in (empty.G, empty.h, empty.softenable):
                array.flags.writeable = False
        return empty

    @classmethod
    def stack(cls, constraints: Sequence["Constraint"], dof: int) -> "Constraint":
        """All rows of several constraints, in order (their ``info`` merged by label group)."""
        if not constraints:
            return cls.empty(dof)
        info: dict[str, Any] = {}
        for constraint in constraints:
            info.update(constraint.info)
        # Every part was validated when it was made, so the stack needs no second check.
        return cls.trusted(
            np.vstack([c.G for c in constraints]),
            np.concatenate([c.h for c in constraints]),
            tuple(label for c in constraints for label in c.labels),
            np.concatenate([c.softenable for c in constraints]),
            info,
        )

    def violation(self, dq: Array) -> Array:
        """(m,) max(0, G Δq − h) per row."""
        return np.maximum(self.G @ np.asarray(dq, dtype=np.float64) - self.h, 0.0)


_EMPTY: dict[int, Constraint] = {}


@dataclass(frozen=True)
class Box:
    """Bounds lower ≤ Δq ≤ upper (±inf where absent) with the label of each side.

    Attributes:
        lower, upper: (n,) bounds; a hard limit's box always contains 0.
        lower_labels, upper_labels: (n,) row label of each side ("" where absent).
    """

    lower: Array
    upper: Array
    lower_labels: tuple[str, ...]
    upper_labels: tuple[str, ...]

    @classmethod
    def of_constraint(cls, constraint: Constraint) -> "Box":
        """The box of a constraint whose rows are ±unit vectors (one coordinate each)."""
        n = constraint.G.shape[1]
        lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
        lower_labels, upper_labels = [""] * n, [""] * n
        for row, bound, label in zip(constraint.G, constraint.h, constraint.labels):
            j = int(np.argmax(np.abs(row)))
            if row[j] > 0:
                upper[j], upper_labels[j] = bound / row[j], label
            else:
                lower[j], lower_labels[j] = bound / row[j], label
        return cls(lower, upper, tuple(lower_labels), tuple(upper_labels))

    @staticmethod
    def intersect(boxes: "Sequence[Box]", dof: int) -> "Box":
        """The intersection of several boxes, each side labelled by the tighter one."""
        # On Python floats: a handful of entries, where numpy's per-element indexing costs more.
        lower, upper = [-math.inf] * dof, [math.inf] * dof
        lower_labels, upper_labels = [""] * dof, [""] * dof
        for box in boxes:
            box_lower, box_upper = box.lower.tolist(), box.upper.tolist()
            for j in range(dof):
                if box_lower[j] > lower[j]:
                    lower[j], lower_labels[j] = box_lower[j], box.lower_labels[j]
                if box_upper[j] < upper[j]:
                    upper[j], upper_labels[j] = box_upper[j], box.upper_labels[j]
        return Box(np.array(lower), np.array(upper), tuple(lower_labels), tuple(upper_labels))


class Limit(ABC):
    """Base class of the limits of the step QP.

    Attributes:
        name: the label group of the rows ("joint", "step", "aperture", "collision").
        softenable: whether rows of this limit may be relaxed (by the least amount possible)
            when the hand already violates it; hard limits keep Δq = 0 feasible instead.
    """

    name: str = ""
    softenable: bool = False

    @abstractmethod
    def compute(self, hand: "Hand", q: Array) -> Constraint:
        """The rows G Δq ≤ h of this limit for ``hand`` at configuration ``q``."""

    def compute_near(self, hand: "Hand", q: Array, step_guess: Array) -> Constraint:
        """The rows of :meth:`compute` that may bind for steps like ``step_guess`` (n,).

        By default all of them. A limit that leaves rows out (the collision limit,
        :mod:`graspqp.limits.row_pruning`) puts a :class:`~graspqp.limits.row_pruning.RowPruning`
        in ``info["pruning"]``: the caller must check the step it solves for with it and
        rebuild with :meth:`compute` when the check fails (:func:`graspqp.step.solve_step` does).
        """
        return self.compute(hand, q)

    def box(self, hand: "Hand", q: Array) -> "Box | None":
        """The same limit as bounds lower ≤ Δq ≤ upper, for limits made only of
        single-coordinate rows (joint and step limits); None for the others.

        The step QP passes these as the QP's box bounds, which active-set solvers treat
        as simple bounds (cheaper than general rows). ``q`` is the step's validated (n,)
        configuration (:meth:`~graspqp.hands.Hand.check_configuration`).
        """
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


def labelled_rows(
    rows: Iterable[tuple[str, Array, float]], dof: int, softenable: bool, info: dict[str, Any] | None = None
) -> Constraint:
    """A :class:`Constraint` from (label, G row, h) triples."""
    items = list(rows)
    if not items:
        return Constraint(np.zeros((0, dof)), np.zeros(0), (), np.zeros(0, dtype=bool), info or {})
    labels = tuple(item[0] for item in items)
    G = np.array([item[1] for item in items], dtype=np.float64).reshape(len(items), dof)
    h = np.array([item[2] for item in items], dtype=np.float64)
    return Constraint(G, h, labels, np.full(len(items), softenable), info or {})
