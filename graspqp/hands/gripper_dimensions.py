"""The two-finger gripper's dimensions and workspace, checked (:class:`~graspqp.hands.TwoFingerGripper`).

Default dimensions (Barrett BH8-like, in metres): ρ = 0.0125 (25 mm rounded fingertips,
the width of a Barrett finger), finger length ℓ = 0.10 from the palm face to the fingertip
centre (Barrett fingers: 0.070 m proximal + 0.058 m distal link, partly flexed in a pinch),
links 0.016 m square, palm 0.08 x 0.12 x 0.05 m, aperture (distance between fingertip
centres) 0.03 to 0.20 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import as_positive, as_vector, as_workspace
from ..errors import InvalidInputError

__all__ = [
    "DEFAULT_APERTURE_RANGE",
    "DEFAULT_FINGERTIP_RADIUS",
    "DEFAULT_FINGER_LENGTH",
    "DEFAULT_LINK_THICKNESS",
    "DEFAULT_PALM_EXTENTS",
    "GripperDimensions",
    "check_dimensions",
]

Array = NDArray[np.float64]

DEFAULT_FINGERTIP_RADIUS = 0.0125
DEFAULT_FINGER_LENGTH = 0.10
DEFAULT_LINK_THICKNESS = 0.016
DEFAULT_PALM_EXTENTS = (0.08, 0.12, 0.05)
DEFAULT_APERTURE_RANGE = (0.03, 0.20)


@dataclass(frozen=True)
class GripperDimensions:
    """Checked sizes (m): ρ, ℓ, link side, palm extents, (a_min, a_max), and the palm-origin workspace."""

    fingertip_radius: float
    finger_length: float
    link_thickness: float
    palm_extents: Array
    aperture_range: tuple[float, float]
    position_low: Array
    position_high: Array


def check_dimensions(fingertip_radius: float, finger_length: float, link_thickness: float, palm_extents: ArrayLike,
                     aperture_range: tuple[float, float],
                     workspace: tuple[ArrayLike, ArrayLike] | None) -> GripperDimensions:
    """The gripper's dimensions, checked: ℓ > 2ρ, link side < 2ρ, palm sides > 0,
    2ρ ≤ a_min < a_max, workspace lower < upper.

    Raises:
        InvalidInputError: naming the first bad argument.
    """
    rho = as_positive(fingertip_radius, "fingertip_radius")
    length = as_positive(finger_length, "finger_length")
    link = as_positive(link_thickness, "link_thickness")
    palm = as_vector(palm_extents, "palm_extents", 3)
    if np.any(palm <= 0):
        raise InvalidInputError(f"palm_extents must all be > 0, got {palm.tolist()}", "palm_extents")
    if length <= 2.0 * rho:
        raise InvalidInputError(
            f"finger_length ({length:g} m) must exceed the fingertip diameter ({2 * rho:g} m)", "finger_length")
    if link >= 2.0 * rho:
        raise InvalidInputError(
            f"link_thickness ({link:g} m) must be below the fingertip diameter ({2 * rho:g} m)", "link_thickness")
    try:
        low, high = (float(v) for v in aperture_range)
    except (TypeError, ValueError):
        raise InvalidInputError(f"aperture_range must be (a_min, a_max), got {aperture_range!r}", "aperture_range") from None
    if not (np.isfinite(low) and np.isfinite(high) and 2.0 * rho <= low < high):
        raise InvalidInputError(
            f"aperture_range needs 2*rho = {2 * rho:g} <= a_min < a_max (finite, metres), got ({low}, {high})",
            "aperture_range",
        )
    position_low, position_high = as_workspace(workspace)
    return GripperDimensions(rho, length, link, palm, (low, high), position_low, position_high)
