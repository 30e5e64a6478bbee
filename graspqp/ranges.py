"""The documented valid ranges of every input (README "Valid ranges") and the scalar check against them.

Values outside are refused at the boundary (:mod:`graspqp._validate`, which re-exports all of
this). Only the standard library is imported here, so the command line's option types and
defaults (``mesh-grasp --help``) and the dataset settings cost no numpy.
"""

from __future__ import annotations

import math
import sys

from .errors import InvalidInputError

__all__ = [
    "LAW_PARAMETER_MAX", "LENGTH_MAX", "LENGTH_MIN", "MASS_MAX", "MASS_MIN", "MAX_BATCH", "MAX_CONTACTS",
    "MAX_EDGES", "MAX_MOVE_MAX", "MAX_NOISE_SAMPLES", "MAX_RESTARTS", "MAX_SAMPLES", "MAX_SEED", "MAX_STEPS",
    "MAX_TOTAL_CONTACTS", "MU_MAX", "NULL_THRESHOLD_MAX", "SOLVER_TOL_MAX", "STEP_MAX", "TOL_MAX",
    "WEIGHT_MAX", "as_positive",
]

LENGTH_MIN = 1e-6
"""Smallest length accepted (metres): characteristic lengths, torsion > 0, shape dimensions."""
LENGTH_MAX = 1e3
"""Largest length or coordinate magnitude accepted (metres)."""
MU_MAX = 1e3
"""Largest friction coefficient μ accepted."""
MAX_EDGES = 64
"""Most friction-cone edges m accepted (W has m (+2) columns per contact)."""
MAX_CONTACTS = 128
"""Most contacts k per grasp accepted by the closure functions (the LP grows as k²)."""
MAX_BATCH = 100_000
"""Most grasps per closure call."""
MAX_TOTAL_CONTACTS = 1_000_000
"""Most contacts B·k over all the grasps of one closure call (W is (B, 6, k·g))."""
MAX_SAMPLES = 10_000_000
"""Most points one ``Surface.sample`` call returns."""
MAX_STEPS = 10_000_000
"""Largest step budget ``max_steps`` accepted (histories grow with the steps taken)."""
MAX_SEED = 2**62
"""Largest seed accepted (refinement escapes, the command line's --seed, datasets)."""
MAX_RESTARTS = 100
"""Most restarts of one hand trial (:func:`graspqp.refinement.refine_hand_with_restarts`)."""
TOL_MAX = 1.0
"""Largest convergence tolerance on ‖f‖ and ‖m‖/L (‖f‖ ≤ k for k unit normals: above 1 most starts count as converged)."""
STEP_MAX = 1.0
"""Largest step factor h (Δx* = h · L · u̇; the default is 0.05)."""
MAX_MOVE_MAX = 1.0
"""Largest cap on a contact's move per iteration, as a fraction of L."""
LAW_PARAMETER_MAX = 1e3
"""Largest approximate null-space damping λ and switching threshold β (‖f‖ ≤ k ≤ 128: β ≥ 128 always switches on)."""
NULL_THRESHOLD_MAX = 1.0
"""Largest threshold on ‖fᵀĴ_f K‖² below which the exact null-space law takes 𝒩 = I (default 10⁻¹²)."""
WEIGHT_MAX = 1e3
"""Largest step-QP weight λ, ν, ε (the tracking term has weight 1; at 10³ a step barely moves)."""
SOLVER_TOL_MAX = 1.0
"""Largest re-check tolerance (relative residuals, the LP's margin threshold): above 1 every answer passes."""
MASS_MIN, MASS_MAX = 1e-6, 1e3
"""Object masses accepted by the physics validation (kg)."""
MAX_NOISE_SAMPLES = 10_000
"""Most pose-noise replays per grasp."""


def _not_real_kinds() -> tuple[type, ...]:
    """bool, str, bytes and complex, and numpy's bool and complex scalars once numpy is loaded.

    A numpy scalar exists only after numpy is imported, so before that the standard types
    are the whole list and this module need not import numpy to refuse them.
    """
    numpy = sys.modules.get("numpy")
    standard = (bool, str, bytes, complex)
    return standard if numpy is None else (*standard, numpy.bool_, numpy.complexfloating)


def as_positive(value: float, name: str, *, allow_zero: bool = False, high: float = float("inf")) -> float:
    """Return ``value`` as a float that is > 0 (or >= 0 with ``allow_zero``) and <= ``high``."""
    if isinstance(value, _not_real_kinds()) or value is None:
        raise InvalidInputError(f"{name} must be a real number, got {value!r}", name)
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}", name) from None
    if not math.isfinite(number) or number < 0 or (number == 0 and not allow_zero) or number > high:
        bound = ">= 0" if allow_zero else "> 0"
        bound += f" and <= {high:g}" if math.isfinite(high) else ""
        raise InvalidInputError(f"{name} must be finite and {bound}, got {value!r}", name)
    return number
