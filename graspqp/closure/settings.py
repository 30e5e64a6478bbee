"""The one friction-model bundle every closure function takes: :class:`ClosureSettings`.

``force_closure``, ``force_closure_batch``, ``ferrari_canny``, ``ferrari_canny_batch``,
``primitive_wrench_matrix``, ``primitive_wrench_matrix_batch`` and :func:`contact_model`
all take a ``settings`` argument (default: ``ClosureSettings()``) and, for convenience,
keyword overrides of its fields (``mu=0.2``, ``contact="hard"``...) that are applied to
it with :meth:`ClosureSettings.replace` — so the defaults exist once, here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

from ..errors import InvalidInputError, UnknownNameError
from .contacts import ContactModel, HardFinger, SoftFinger
from .defaults import CONTACT_MODELS, DEFAULT_CONTACT, DEFAULT_EDGES, DEFAULT_MU

__all__ = ["ClosureSettings", "DEFAULT_CLOSURE", "contact_model"]


@dataclass(frozen=True)
class ClosureSettings:
    """The friction model a grasp is judged with (:mod:`graspqp.closure`).

    The defaults — **soft** contacts, μ = 0.5, 8 cone edges, torsion γ = 0.1 μ L, phase 0 —
    are the refinement loop's and the closure functions' alike. Soft, because graspqp
    refines two-finger grasps as well as three-finger ones, and two point (hard) contacts
    are never force closure in 3-D: every force they apply passes through the line between
    them, so no torque about that line can be resisted (rank W ≤ 5). With torsional friction
    about the normals, a two-finger grasp in non-marginal equilibrium is force closure
    (the paper's Lemma 1), so the loop's converged grasps are judged as the theory says
    they should be. Pass ``ClosureSettings(contact="hard")`` (or ``contact="hard"``) for
    point contacts.

    Attributes:
        mu: Coulomb friction coefficient μ ≥ 0 (dimensionless).
        contact: "soft" (torsional friction about n̂ too) or "hard" (point contact with
            friction), or a :class:`~graspqp.closure.contacts.ContactModel` (which then
            carries its own μ, edges, phase and torsion; the other fields are ignored).
        edges: friction-cone edges m ≥ 3.
        torsion: soft-contact torsion γ in metres (|τ| ≤ γ f_n); None for the default
            γ = 0.1 μ L (:mod:`graspqp.closure.contacts`). Only for soft contacts.
        phase: angle (radians) of the first cone edge from t₁.

    Raises (on construction):
        UnknownNameError: an unknown contact model name.
        InvalidInputError: μ < 0 or not finite, edges < 3, a bad phase, torsion < 0, or a
            torsion given for hard contacts.
    """

    mu: float = DEFAULT_MU
    contact: str | ContactModel = DEFAULT_CONTACT
    edges: int = DEFAULT_EDGES
    torsion: float | None = None
    phase: float = 0.0
    model: ContactModel = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "model", _build_model(self))

    def replace(self, **changes: Any) -> "ClosureSettings":
        """A copy with some fields changed (``settings.replace(mu=0.2)``), validated again.

        Raises:
            TypeError: a keyword that is not a field (mu, contact, edges, torsion, phase).
        """
        unknown = sorted(set(changes) - set(FIELD_NAMES))
        if unknown:
            raise TypeError(
                f"unexpected closure setting(s) {', '.join(map(repr, unknown))}; the settings are: {', '.join(FIELD_NAMES)}"
            )
        return replace(self, **changes) if changes else self

    @classmethod
    def resolve(cls, settings: "ClosureSettings | None", overrides: Mapping[str, Any]) -> "ClosureSettings":
        """``settings`` (default ``ClosureSettings()``) with keyword ``overrides`` applied."""
        if settings is None:
            settings = DEFAULT_CLOSURE
        elif not isinstance(settings, ClosureSettings):
            raise InvalidInputError(
                f"settings must be a ClosureSettings, got {type(settings).__name__}", "settings"
            )
        return settings.replace(**overrides) if overrides else settings


FIELD_NAMES = tuple(f.name for f in fields(ClosureSettings) if f.init)


def _build_model(settings: ClosureSettings) -> ContactModel:
    contact = settings.contact
    if isinstance(contact, ContactModel):
        return contact
    if not isinstance(contact, str):  # an array would compare elementwise ("==" on a numpy array)
        raise UnknownNameError("contact model", repr(contact), CONTACT_MODELS)
    if contact == "hard":
        if settings.torsion is not None:
            raise InvalidInputError(
                "torsion is only meaningful for soft contacts; use contact='soft' or drop torsion",
                "torsion",
            )
        return HardFinger(mu=settings.mu, edges=settings.edges, phase=settings.phase)
    if contact == "soft":
        return SoftFinger(mu=settings.mu, edges=settings.edges, phase=settings.phase, torsion=settings.torsion)
    raise UnknownNameError("contact model", str(contact), CONTACT_MODELS)


DEFAULT_CLOSURE = ClosureSettings()
"""``ClosureSettings()``: the one default of every closure function."""


def contact_model(
    contact: str | ContactModel | None = None, *, settings: ClosureSettings | None = None, **overrides: Any
) -> ContactModel:
    """The contact model of ``settings`` with ``overrides`` (and ``contact``, if given) applied.

    ``contact_model("hard", mu=0.2)`` is ``ClosureSettings(contact="hard", mu=0.2).model``;
    a :class:`~graspqp.closure.contacts.ContactModel` passed as ``contact`` is returned as is.

    Raises:
        UnknownNameError, InvalidInputError: as :class:`ClosureSettings`.
    """
    if isinstance(contact, ContactModel):
        return contact
    if contact is not None:
        overrides = {**overrides, "contact": contact}
    return ClosureSettings.resolve(settings, overrides).model
