r"""Placing a model hand on k chosen fingertip positions (any k): damped least-squares IK.

Given k target fingertip centres t₁ … t_k (on the fingertip-centre surface S_ρ, e.g. a
free-contact equilibrium), find q = (p, r, θ) with
x_{π(i)}(q) = tᵢ for an assignment π of targets to the hand's contacts:

1. *start*: the caller's ``initial`` configuration first (π the identity; e.g. the hand
   configuration whose fingertips the targets were refined from), then for each assignment π (every permutation, in a seeded order) and each joint
   start θ₀ on the hand's closing path (:data:`PATH_FRACTIONS`), the wrist rotation R is the
   Kabsch fit of the hand-frame contacts c_{π(i)}(θ₀) onto the tᵢ (both centred, det R = +1)
   and p puts their centroids together;
2. *damped least squares*: with e = t − x(q) (3k) and J the contacts' Jacobian (3k, n),

       Δq = W⁻¹Jᵀ (J W⁻¹ Jᵀ + λ² I)⁻¹ e,    W = diag(step metric),

   the step scaled so that ‖Δp‖ ≤ :data:`MAX_MOVE` and every angle changes by at most
   :data:`MAX_TURN`; q ← integrate(q, Δq) and θ clipped into the joint bounds. A joint at a
   bound that the step pushes beyond is frozen for that step (its column of J removed), so
   the others take up the residual. Couplings are exact: θ holds the independent
   coordinates only (:mod:`graspqp.hands.model_description`);
3. a start *places* the hand when max_i ‖x_{π(i)} − tᵢ‖ ≤ ``tolerance`` within
   ``iterations`` steps and ``is_clear(q)`` (the caller's collision check, e.g. every body
   clear of the object and the table) holds; the first such q is returned;
4. a start that reaches the targets but is not clear *slides* along the self-motion
   manifold: up to :data:`SLIDE_STEPS` steps each way along the hand's null space
   (Δq = s N₁, N₁ its first basis vector, kept pointing the same way, s so that the largest
   angle moves :data:`SLIDE_TURN`), each followed by the damped least squares back onto the
   targets; the first clear q on the way places the hand (with 3k = n − 1, as the
   three-contact Barrett-like hand, this scans the whole one-dimensional family of poses on
   the targets near the start).

Otherwise the :class:`Placement` says why: the smallest residual reached, or that every
start that reached the targets collided.

The IK needs only the centres (a fingertip is a sphere: it touches the surface along the
normal wherever its centre is on S_ρ); whether the rest of the hand clears the object is the
caller's ``is_clear``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_count, as_number
from ..errors import InvalidInputError
from ..geometry.rotation import log_so3
from .wrist import WRIST_DOF

__all__ = ["MAX_MOVE", "MAX_TURN", "PATH_FRACTIONS", "Placement", "SLIDE_STEPS", "SLIDE_TURN", "slide_until_clear", "place_on_points", "solve_ik"]

Array = NDArray[np.float64]

#: Joint starts θ₀ = θ_open + s (θ_closed − θ_open) tried per assignment.
PATH_FRACTIONS = (0.5, 0.25, 0.75)
#: Largest wrist translation (m) and angle change (rad) per IK step.
MAX_MOVE, MAX_TURN = 0.02, 0.2
#: Null-space steps each way and the largest angle change per step (rad) of a slide (step 4).
SLIDE_STEPS, SLIDE_TURN = 12, 0.05
#: λ of the damped least squares (m).
DAMPING = 1e-3


@dataclass(frozen=True)
class Placement:
    """What :func:`place_on_points` found.

    ``configuration``: q (None when not placed); ``assignment``: π, target i on contact π(i);
    ``residual``: max_i ‖x_{π(i)} − tᵢ‖ of the returned (or the best unplaced) start (m);
    ``reason``: why nothing was placed ("" when placed); ``tried``: starts run.
    """

    configuration: Array | None
    assignment: tuple[int, ...]
    residual: float
    reason: str
    tried: int

    @property
    def placed(self) -> bool:
        return self.configuration is not None


def _kabsch(local: Array, targets: Array) -> Array:
    """The rotation R minimising Σ‖R (cᵢ − c̄) − (tᵢ − t̄)‖², det R = +1."""
    a, b = local - local.mean(axis=0), targets - targets.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    sign = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    return vt.T @ np.diag([1.0, 1.0, sign]) @ u.T


def _start(hand: Any, theta: Array, order: tuple[int, ...], targets: Array) -> Array:
    """q with joints θ and the wrist fitted (module docstring, step 1); ``order[i]`` = π(i)."""
    local = hand.fingertips(np.concatenate([np.zeros(WRIST_DOF), theta]))[list(order)]
    rotation = _kabsch(local, targets)
    return np.concatenate([targets.mean(axis=0) - rotation @ local.mean(axis=0), log_so3(rotation), theta])


def _dls_step(J: Array, error: Array, inverse_metric: Array, free: Array) -> Array:
    """Δq = W⁻¹Jᵀ(J W⁻¹ Jᵀ + λ²I)⁻¹ e over the ``free`` columns (the others 0)."""
    weighted = J * (inverse_metric * free)
    gram = weighted @ J.T + DAMPING**2 * np.eye(J.shape[0])
    return weighted.T @ np.linalg.solve(gram, error)


def _scaled(hand: Any, dq: Array) -> Array:
    """Δq shrunk so that ‖Δp‖ ≤ MAX_MOVE and every angle moves at most MAX_TURN."""
    angles = np.array([kind == "angle" for kind in hand.coordinate_kinds])
    scale = min(1.0, MAX_MOVE / max(float(np.linalg.norm(dq[0:3])), 1e-12),
                MAX_TURN / max(float(np.max(np.abs(dq[angles]))) if angles.any() else 0.0, 1e-12))
    return dq * scale


def solve_ik(hand: Any, q: Array, targets: Array, order: tuple[int, ...], iterations: int,
             tolerance: float) -> tuple[Array, float]:
    """(q, max residual) after damped least squares from q (module docstring, step 2)."""
    rows = np.concatenate([[3 * j, 3 * j + 1, 3 * j + 2] for j in order])
    inverse_metric = 1.0 / hand.step_metric
    low, high = hand.lower, hand.upper
    residual = np.inf
    for _ in range(iterations):
        error = (targets - hand.fingertips(q)[list(order)]).ravel()
        residual = float(np.max(np.linalg.norm(error.reshape(-1, 3), axis=1)))
        if residual <= tolerance:
            break
        J = hand.jacobian_unchecked(q)[rows]
        free = np.ones(hand.dof)
        dq = _dls_step(J, error, inverse_metric, free)
        pushed = ((q <= low + 1e-12) & (dq < 0)) | ((q >= high - 1e-12) & (dq > 0))
        if pushed.any():  # joints at a bound stay there; the others take up the residual
            free[pushed] = 0.0
            dq = _dls_step(J, error, inverse_metric, free)
        q = hand.integrate_unchecked(q, _scaled(hand, dq))
        q[WRIST_DOF:] = np.clip(q[WRIST_DOF:], low[WRIST_DOF:], high[WRIST_DOF:])
    return q, residual


def slide_until_clear(hand: Any, q: Array, targets: Array, order: tuple[int, ...], is_clear: Callable[[Array], bool],
                      tolerance: float) -> tuple[Array, float] | None:
    """(the first clear q on the targets along the null space from q, each way, its residual) (module
    docstring, step 4), or None."""
    angles = np.array([kind == "angle" for kind in hand.coordinate_kinds])
    for sign in (1.0, -1.0):
        current, previous = q, None
        for _ in range(SLIDE_STEPS):
            basis = hand.null_space_unchecked(current)
            if basis.shape[1] == 0:
                return None
            direction = sign * basis[:, 0] if previous is None else basis[:, 0] * np.sign(basis[:, 0] @ previous or 1.0)
            previous = direction
            largest = float(np.max(np.abs(direction[angles]))) if angles.any() else 1.0
            current = hand.integrate_unchecked(current, SLIDE_TURN * direction / max(largest, 1e-12))
            current, residual = solve_ik(hand, current, targets, order, 50, tolerance)
            if residual <= tolerance and is_clear(current):
                return current, residual
    return None


def _starts(hand: Any, targets: Array, seed: Any, initial: Array | None) -> list[tuple[tuple[int, ...], Callable[[], Array]]]:
    """(π, a function making the start) in the order tried (module docstring, step 1)."""
    k = targets.shape[0]
    orders = list(itertools.permutations(range(k)))
    rng = np.random.default_rng(seed)
    orders = [orders[i] for i in rng.permutation(len(orders))]
    opened, closed = hand.closing_path
    found: list[tuple[tuple[int, ...], Callable[[], Array]]] = []
    if initial is not None:
        found.append((tuple(range(k)), lambda: initial.copy()))
    for order in orders:
        for fraction in PATH_FRACTIONS:
            theta = opened + fraction * (closed - opened)
            found.append((order, lambda theta=theta, order=order: _start(hand, theta, order, targets)))
    return found


def place_on_points(hand: Any, targets: ArrayLike, *,
                    is_clear: Callable[[Array], bool] | None = None, initial: ArrayLike | None = None,
                    seed: Any = 0, iterations: int = 200, tolerance: float = 1e-4) -> Placement:
    """A configuration of ``hand`` with its k contacts on the k ``targets`` (module docstring).

    Args:
        hand: a hand with closing_path, fingertips, jacobian_unchecked, integrate_unchecked
            and bounds (a :class:`~graspqp.hands.ModelHand`).
        targets: (k, 3) fingertip centres, k = hand.contact_count.
        is_clear: the caller's collision check of a placed q (None: everything is clear).
        initial: (n,) the first start, contact i on target i (None: only the fitted starts).
        seed: orders the assignments (``numpy.random.default_rng(seed)``).
        iterations, tolerance: IK steps per start and the largest residual (m) that places.

    Raises:
        InvalidInputError: targets of the wrong shape or non-finite, a hand without a closing path.
    """
    if not hasattr(hand, "closing_path"):
        raise InvalidInputError(f"{type(hand).__name__} has no closing path to start the placement from", "hand")
    k = hand.contact_count
    points = np.asarray(targets, dtype=np.float64)
    if points.shape != (k, 3) or not np.all(np.isfinite(points)):
        raise InvalidInputError(f"targets must be ({k}, 3) finite fingertip centres, got shape {points.shape}", "targets")
    iterations = as_count(iterations, "iterations", low=1, high=100_000)
    tolerance = as_number(tolerance, "tolerance", low=0.0, high=1.0, unit="m")
    starts = _starts(hand, points, seed, None if initial is None else hand.check_configuration(initial, "initial"))
    best: tuple[float, tuple[int, ...]] = (np.inf, tuple(range(k)))
    tried, collided = 0, 0
    for order, make in starts:
        q = make()
        tried += 1
        q, residual = solve_ik(hand, q, points, order, iterations, tolerance)
        if residual < best[0]:
            best = (residual, order)
        if residual > tolerance:
            continue
        if is_clear is None or is_clear(q):
            return Placement(q, tuple(order), residual, "", tried)
        slid = slide_until_clear(hand, q, points, order, is_clear, tolerance)
        if slid is not None:
            return Placement(slid[0], tuple(order), slid[1], "", tried)
        collided += 1
    if collided:
        reason = f"{collided} of {tried} starts reached the targets but collided"
    else:
        reason = f"no start reached the targets: smallest residual {best[0]:.3g} m > tolerance {tolerance:.3g} m"
    return Placement(None, best[1], float(best[0]), reason, tried)
