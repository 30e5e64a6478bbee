"""The weights of the step QP (:mod:`graspqp.step.build` gives the objective they enter)."""

from __future__ import annotations

from dataclasses import dataclass

from .._validate import as_positive
from ..errors import InvalidInputError

__all__ = ["StepSettings"]


@dataclass(frozen=True)
class StepSettings:
    """Weights of the step QP.

    Attributes:
        damping: λ ≥ 0, weight of ½ λ Δqᵀ diag(M) Δq (M the hand's step metric).
        null_damping: ν ≥ 0, weight of ½ ν ‖Nᵀ Δq‖² on the hand's null space.
        normal_gain: g in [0, 1], fraction of the fingertip's distance from the surface
            corrected per step.
        relaxation_weight: ε > 0, weight of the tracking objective in the relaxation QP
            (:func:`graspqp.step.build_relaxation`).

    Raises:
        InvalidInputError: a negative weight, g outside [0, 1], or ε ≤ 0.
    """

    damping: float = 1e-4
    null_damping: float = 1e-4
    normal_gain: float = 1.0
    relaxation_weight: float = 1e-3

    def __post_init__(self) -> None:
        as_positive(self.damping, "damping", allow_zero=True)
        as_positive(self.null_damping, "null_damping", allow_zero=True)
        gain = as_positive(self.normal_gain, "normal_gain", allow_zero=True)
        if gain > 1.0:
            raise InvalidInputError(f"normal_gain must be in [0, 1], got {self.normal_gain!r}", "normal_gain")
        as_positive(self.relaxation_weight, "relaxation_weight")
