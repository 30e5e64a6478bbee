r"""Building the step QP: follow the law's displacement as closely as the hand's limits allow.

For a hand at configuration q with fingertip Jacobian J (3k x n), the step Δq solves

    minimise    ½ ‖J Δq − Δx*‖² + ½ λ Δqᵀ diag(M) Δq + ½ ν ‖Nᵀ Δq‖²
    subject to  lower ≤ Δq ≤ upper                (joint and step limits: box bounds)
                G Δq ≤ h                          (aperture and collision rows)

i.e. the QP ½ Δqᵀ P Δq + qᵀ Δq with P = JᵀJ + λ diag M + ν N Nᵀ and q = −Jᵀ Δx* (− P z
near a limit, z = N Nᵀ Δq_e the escape step of :mod:`graspqp.step.escape`, when
``escape_gain`` > 0), where
Δx* stacks each contact's desired displacement

    Δx*ᵢ = (the law's tangent displacement)ᵢ − g · dᵢ · n̂ᵢ,

dᵢ the signed distance of fingertip centre i from the surface it moves on and n̂ᵢ the
outward normal there: the normal term (gain g, default 1) pulls each fingertip centre back
onto the offset surface, so the fingertips keep touching lightly. M is the hand's
:attr:`~graspqp.hands.Hand.step_metric` and λ a small damping (default 1e-4). N is a basis
of the hand's null space (:meth:`~graspqp.hands.Hand.null_space`: steps that leave the
fingertips in place; for the gripper the spin about the fingertip line) and ν its extra
damping (default 1e-4 m² per unit²). Null-space steps do not change the tracking term, so
ν changes nothing without limits (the null component is 0 then anyway); it makes P well
conditioned (λ·ℓ² alone is 1e-6 on the gripper's spin, and interior-point and ADMM
backends then leave errors of 1e-5 to 1e-3 rad there, measured) while keeping the spin
cheap against tracking errors (ν/ℓ_palm² ≈ 0.006), so a limit is met by spinning the palm
rather than by leaving the law's path.

With no limit active the solution is the damped least-squares step
Δq = P⁻¹ Jᵀ Δx*, i.e. the law's own motion up to O(λ) (exactly for free contacts with λ = 0).

Building is kept apart from solving (:mod:`graspqp.step.solve`), so tests can inspect P, q,
G, h and the problems can be saved and re-solved by every backend.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_finite
from ..errors import InvalidInputError
from ..hands.base import Hand
from ..limits.base import Box, Constraint, Limit
from ..optim import QPProblem
from ..surfaces.base import SurfacePoint
from .escape import escape_step
from .settings import StepSettings

__all__ = ["MET_TOLERANCE", "StepMetadata", "build_step", "build_step_unchecked", "check_limits"]

Array = NDArray[np.float64]

#: Soft rows violated by less than this (metres, at Δq = 0) count as met and are not relaxed.
MET_TOLERANCE = 1e-9


@dataclass
class StepMetadata:
    """What :func:`build_step` built, to read a solution back and to report it.

    Attributes:
        n: the hand's step dimension (the QP may have more variables: slacks).
        jacobian: (3k, n) J.
        target: (3k,) Δx*, the law's displacement plus the normal term.
        tangent: (3k,) the law's part of Δx*.
        constraint: the G rows (aperture, collision...).
        box: the box bounds from joint and step limits.
        soft_rows: indices of the rows of ``constraint`` violated at Δq = 0
            (h < −:data:`MET_TOLERANCE`), to be relaxed before solving
            (:func:`graspqp.step.build_relaxation`).
        settings: the weights the problem was built with.
        info: what the limits reported (distances, aperture).
        pruning: the checks of the limits that left rows out (``build_step_unchecked(...,
            prune=True)``, :mod:`graspqp.limits.row_pruning`); :func:`graspqp.step.solve_step`
            checks its solution with them and solves ``rebuild()`` (the full problem) when one fails.
        rebuild: () → (problem, metadata) of the full step, when ``pruning`` is not empty.
    """

    n: int
    jacobian: Array
    target: Array
    tangent: Array
    constraint: Constraint
    box: Box
    soft_rows: tuple[int, ...] = ()
    settings: StepSettings = field(default_factory=StepSettings)
    info: dict[str, Any] = field(default_factory=dict)
    pruning: tuple[Any, ...] = ()
    rebuild: Callable[[], tuple[QPProblem, "StepMetadata"]] | None = None

    def unconstrained(self, damping: float, metric: Array, null_space: Array | None = None,
                      null_damping: float = 0.0) -> Array:
        """(n,) the damped least-squares step P⁻¹ Jᵀ Δx*, P = JᵀJ + λ diag M + ν N Nᵀ (no limits)."""
        J = self.jacobian
        P = J.T @ J + damping * np.diag(metric)
        if null_space is not None and null_space.shape[1]:
            P = P + null_damping * (null_space @ null_space.T)
        return np.linalg.solve(P, J.T @ self.target)


def _as_array(value: ArrayLike, name: str, shape: tuple[int, ...]) -> Array:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be numeric with shape {shape}", name) from None
    if array.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {array.shape}", name)
    check_finite(array, name)
    return array


def check_limits(limits: Sequence[Any]) -> tuple[Limit, ...]:
    """``limits`` as a tuple, every entry a :class:`~graspqp.limits.Limit`.

    Raises:
        InvalidInputError: ``limits`` is not a list (or other iterable), or naming the first
            entry that is not a Limit.
    """
    if isinstance(limits, (str, bytes)) or not hasattr(limits, "__iter__"):
        raise InvalidInputError(f"limits must be a list of Limit instances, got {type(limits).__name__}", "limits")
    limits = tuple(limits)
    for limit in limits:
        if not isinstance(limit, Limit):
            raise InvalidInputError(f"limits must be Limit instances, got {type(limit).__name__}", "limits")
    return limits


def build_step_unchecked(
    hand: Hand,
    q: Array,
    normals: Array,
    distance: Array,
    desired: Array,
    limits: Sequence[Limit],
    settings: StepSettings,
    prune: bool = False,
) -> tuple[QPProblem, StepMetadata]:
    """:func:`build_step` on arrays the caller has validated: the stepper's fast path.

    Args:
        hand: the hand.
        q: (n,) float64 configuration, finite (as :meth:`~graspqp.hands.Hand.check_configuration` returns).
        normals: (k, 3) outward normals at the fingertips' surface points.
        distance: (k,) signed distances of the fingertip centres from the surface.
        desired: (k, 3) the law's tangent displacement per contact.
        limits: Limit instances.
        settings: the weights.
        prune: leave out the collision rows that cannot bind for steps like the unconstrained
            one (:meth:`~graspqp.limits.Limit.compute_near`; not with the escape term, which
            reads rows farther out); the metadata then carries the checks that
            :func:`graspqp.step.solve_step` applies to its solution, rebuilding in full if needed.

    Nothing is checked here; the answers to the problem are re-checked as always.
    """
    n = hand.dof
    J = hand.jacobian_unchecked(q)
    tangent = desired.reshape(-1)
    target = tangent - settings.normal_gain * (distance[:, None] * normals).reshape(-1)
    P = J.T @ J
    if settings.damping:
        P.flat[:: n + 1] += settings.damping * hand.step_metric  # the diagonal
    basis = None
    if settings.null_damping:
        basis = hand.null_space_unchecked(q)
        if basis.shape[1]:
            P += settings.null_damping * (basis @ basis.T)
    linear = -(J.T @ target)
    prunable = prune and not settings.escape_gain and any(type(limit).compute_near is not Limit.compute_near
                                                          for limit in limits)
    guess = np.linalg.solve(P, -linear) if prunable else None  # the unconstrained step
    boxes, constraints = [], []
    for limit in limits:
        box = limit.box(hand, q)
        if box is not None:
            boxes.append(box)
        else:
            constraints.append(limit.compute(hand, q) if guess is None else limit.compute_near(hand, q, guess))
    box = Box.intersect(boxes, n)
    constraint = Constraint.stack(constraints, n)
    escape = escape_step(hand, q, box, constraint, settings)
    if escape is not None:  # only near a limit: elsewhere P and q stay bit-identical
        basis = hand.null_space_unchecked(q) if basis is None else basis
        null_escape = basis @ (basis.T @ escape)
        linear = linear - P @ null_escape
    has_box = bool(np.isfinite(box.lower).any() or np.isfinite(box.upper).any())
    lower = box.lower if has_box else None
    upper = box.upper if has_box else None
    # Arrays built here (float64, right shapes, symmetric P): the trusted constructor skips
    # their conversions but still rejects bad values; every answer is re-checked as usual.
    if constraint.rows:
        problem = QPProblem.trusted(P, linear, constraint.G, constraint.h, lb=lower, ub=upper,
                                    row_labels=constraint.labels)
    else:
        problem = QPProblem.trusted(P, linear, lb=lower, ub=upper)
    # A row met to within rounding (a pair resting exactly at d_safe) is not a conflict.
    violated = np.flatnonzero(constraint.softenable & (constraint.h < -MET_TOLERANCE))
    metadata = StepMetadata(n, J, target, tangent, constraint, box, tuple(int(i) for i in violated), settings,
                            info=dict(constraint.info))
    if guess is not None:
        metadata.pruning = tuple(c.info["pruning"] for c in constraints if "pruning" in c.info)
        if metadata.pruning:
            metadata.rebuild = lambda: build_step_unchecked(hand, q, normals, distance, desired, limits, settings)
    return problem, metadata


def build_step(
    hand: Hand,
    q: ArrayLike,
    surface_point: SurfacePoint,
    desired: ArrayLike,
    limits: Sequence[Limit] = (),
    *,
    settings: StepSettings | None = None,
) -> tuple[QPProblem, StepMetadata]:
    """The step QP for ``hand`` at ``q`` (see the module docstring), not solved.

    Args:
        hand: the hand.
        q: (n,) its configuration.
        surface_point: the surface query of its k fingertip centres (normals, distances).
        desired: (k, 3) the law's tangent displacement per contact (metres).
        limits: the limits to obey.
        settings: the QP's weights (:class:`~graspqp.step.StepSettings`).

    Returns:
        (the :class:`~graspqp.optim.QPProblem`, the :class:`StepMetadata` to read it back).
        When ``metadata.soft_rows`` is not empty the problem is infeasible or nearly so
        as built; :func:`graspqp.step.solve_step` relaxes it first.

    Raises:
        InvalidInputError: a hand that is not a Hand, shapes that do not match it, NaN, bad settings.
    """
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
    settings = settings or StepSettings()
    config = hand.check_configuration(q)
    if config.ndim != 1:
        raise InvalidInputError("build_step takes one configuration (n,)", "q")
    k = hand.contact_count
    if not isinstance(surface_point, SurfacePoint) or len(surface_point) != k:
        raise InvalidInputError(f"surface_point must be a SurfacePoint of the hand's {k} fingertips", "surface_point")
    displacement = _as_array(desired, "desired", (k, 3))
    checked = check_limits(limits)
    return build_step_unchecked(hand, config, surface_point.normal, surface_point.distance, displacement, checked,
                                settings)
