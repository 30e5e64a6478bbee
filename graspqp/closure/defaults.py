"""The friction model's defaults as plain constants: soft contacts, μ = 0.5, m = 8 cone edges.

:class:`~graspqp.closure.settings.ClosureSettings` takes its field defaults from here and
:mod:`graspqp.closure.contacts` its ``DEFAULT_EDGES`` and ``CONTACT_MODELS``; this module
imports nothing, so the command line's option defaults (``mesh-grasp --help``) cost no numpy.
"""

from __future__ import annotations

__all__ = ["CONTACT_MODELS", "DEFAULT_CONTACT", "DEFAULT_EDGES", "DEFAULT_MU"]

DEFAULT_MU = 0.5
"""Default Coulomb friction coefficient μ."""

DEFAULT_CONTACT = "soft"
"""Default contact model (torsional friction about n̂: two-finger grasps can be force closure)."""

DEFAULT_EDGES = 8
"""Default number m of friction-cone edges."""

CONTACT_MODELS = ("hard", "soft")
"""Names accepted as ``contact`` (:class:`graspqp.closure.settings.ClosureSettings`)."""
