"""Placing a two-contact model hand on two fingertip positions (what the starts need).

The joints move along the hand's closing path θ(t) = θ_open + t (θ_closed − θ_open),
t ∈ [0, 1]. For target centres p₁, p₂ at distance d, t is the first root of
‖c₂(θ(t)) − c₁(θ(t))‖ = d from the open end (a grid of :data:`PATH_SAMPLES` points, then
bisection), c₁, c₂ the hand-frame contacts. The wrist rotation R then maps the hand-frame
frame (x_h, y_h, z_h) — y_h along c₂ − c₁, z_h the hand's z axis made orthogonal to it —
onto (ŷ × ẑ, ŷ, ẑ) with ŷ along p₂ − p₁ and ẑ the approach made orthogonal to ŷ, and the
position puts the contacts' midpoint on (p₁ + p₂)/2.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError

__all__ = ["PATH_SAMPLES", "aperture_along_path", "joints_for_aperture", "two_contact_pose"]

Array = NDArray[np.float64]

#: Grid points on the closing path for the aperture search.
PATH_SAMPLES = 64


def _local_contacts(hand: Any, theta: Array) -> Array:
    return hand.fingertips(np.concatenate([np.zeros(6), theta]))


def aperture_along_path(hand: Any, samples: int = PATH_SAMPLES) -> tuple[Array, Array]:
    """(t (samples,), the contacts' distance at θ(t)) along the closing path."""
    opened, closed = hand.closing_path
    ts = np.linspace(0.0, 1.0, samples)
    gaps = []
    for t in ts:
        x = _local_contacts(hand, opened + t * (closed - opened))
        gaps.append(float(np.linalg.norm(x[1] - x[0])))
    return ts, np.array(gaps)


def joints_for_aperture(hand: Any, distance: float) -> Array | None:
    """θ on the closing path with contacts ``distance`` apart (first root from the open end), or None."""
    opened, closed = hand.closing_path
    ts, gaps = aperture_along_path(hand)
    crossing = np.flatnonzero((gaps[:-1] - distance) * (gaps[1:] - distance) <= 0.0)
    if crossing.size == 0:
        return None
    low, high = ts[crossing[0]], ts[crossing[0] + 1]
    sign_low = gaps[crossing[0]] - distance
    for _ in range(40):
        middle = 0.5 * (low + high)
        x = _local_contacts(hand, opened + middle * (closed - opened))
        value = float(np.linalg.norm(x[1] - x[0])) - distance
        if value * sign_low > 0:
            low = middle
        else:
            high = middle
    return opened + 0.5 * (low + high) * (closed - opened)


def two_contact_pose(hand: Any, theta: Array, p1: Array, p2: Array, approach: Array) -> Array:
    """The configuration (p, r, θ) with the contacts of θ centred on p₁, p₂, approaching along ``approach``."""
    from ..geometry.rotation import log_so3

    local = _local_contacts(hand, theta)
    y_h = (local[1] - local[0]) / np.linalg.norm(local[1] - local[0])
    z_h = np.array([0.0, 0.0, 1.0]) - y_h[2] * y_h
    if np.linalg.norm(z_h) < 1e-9:
        raise InvalidInputError("the hand's contact line is along its z axis", "approach")
    z_h /= np.linalg.norm(z_h)
    y = (p2 - p1) / np.linalg.norm(p2 - p1)
    z = approach - np.dot(approach, y) * y
    if np.linalg.norm(z) < 1e-9 * max(1.0, float(np.linalg.norm(approach))):
        raise InvalidInputError("approach must not be parallel to the fingertip line", "approach")
    z /= np.linalg.norm(z)
    world = np.column_stack([np.cross(y, z), y, z])
    hand_frame = np.column_stack([np.cross(y_h, z_h), y_h, z_h])
    rotation = world @ hand_frame.T
    position = 0.5 * (p1 + p2) - rotation @ (0.5 * (local[0] + local[1]))
    return np.concatenate([position, log_so3(rotation), theta])
