"""``refine_hand`` and ``refine_hand_batch``: deprecated, kept for one release.

Use :func:`graspqp.refine` / :func:`graspqp.refine_batch` with ``hand=`` instead (they also
judge closure; pass ``closure=None`` for what these returned). ``settings=`` is now
``step_settings=``.
"""

from __future__ import annotations

import warnings
from typing import Any, Sequence

from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..hands.base import Hand
from ..laws import LawLike
from ..limits.base import Limit
from ..step import StepSettings
from .api import refine_batch
from .result import RefineResult

__all__ = ["refine_hand", "refine_hand_batch"]


def _warn(name: str) -> None:
    warnings.warn(
        f"graspqp.{name}() is deprecated and will be removed in the next release; use "
        f"graspqp.{name.replace('_hand', '')}(surface, initial, law, hand=hand, ..., closure=None)",
        DeprecationWarning,
        stacklevel=3,
    )


def refine_hand_batch(
    surface: Any, hand: Hand, initial_configuration: ArrayLike, law: LawLike = "exact", *,
    limits: Sequence[Limit] | None = None, solver: Any = None, settings: StepSettings | None = None,
    **options: Any,
) -> list[RefineResult]:
    """Deprecated: ``refine_batch(surface, initial_configuration, law, hand=hand, closure=None, ...)``."""
    _warn("refine_hand_batch")
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
    return refine_batch(surface, initial_configuration, law, hand=hand, limits=limits, solver=solver,
                        step_settings=settings, closure=None,
                        **{"restarts": 0, **options})


def refine_hand(
    surface: Any, hand: Hand, initial_configuration: ArrayLike, law: LawLike = "exact", *,
    limits: Sequence[Limit] | None = None, solver: Any = None, settings: StepSettings | None = None,
    **options: Any,
) -> RefineResult:
    """Deprecated: ``refine(surface, initial_configuration, law, hand=hand, closure=None, ...)``."""
    _warn("refine_hand")
    if not isinstance(hand, Hand):
        raise InvalidInputError(f"hand must be a Hand, got {type(hand).__name__}", "hand")
    config = hand.check_configuration(initial_configuration, "initial_configuration")
    if config.ndim != 1:
        raise InvalidInputError(
            "refine_hand() takes one configuration (n,); use refine_hand_batch() for (B, n)", "initial_configuration"
        )
    return refine_batch(surface, config[None, :], law, hand=hand, limits=limits, solver=solver,
                        step_settings=settings, closure=None,
                        **{"restarts": 0, **options})[0]
