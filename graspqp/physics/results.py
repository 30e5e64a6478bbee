"""What a validation returns: typed outcomes of the settle, each disturbance, and the whole run.

Every result converts to plain JSON types with ``to_dict()`` (arrays to lists), for reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

__all__ = [
    "DisturbanceOutcome",
    "FAILURE_REASONS",
    "RobustnessResult",
    "SettleOutcome",
    "Timings",
    "ValidationResult",
]

#: Why a phase failed: the object moved or turned too far, a fingertip lost it, a hand body
#: started inside it, or the simulation blew up.
FAILURE_REASONS = ("drift", "rotation", "lost_contact", "penetration", "unstable")


def _plain(value: Any) -> Any:
    """JSON-ready copy: arrays and numpy scalars to Python types, dataclasses to dicts."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(item) for item in value]
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    if hasattr(value, "__dataclass_fields__"):
        return {f.name: _plain(getattr(value, f.name)) for f in fields(value)}
    return value


class _Plain:
    def to_dict(self) -> dict[str, Any]:
        """Plain JSON types (see the module docstring)."""
        return _plain(self)


@dataclass(frozen=True)
class SettleOutcome(_Plain):
    """The squeeze and settle phase.

    Attributes:
        stable: the object stayed within the drift limits and every fingertip touches it.
        reason: "" when stable, else one of :data:`FAILURE_REASONS`.
        position_drift: largest centre-of-mass displacement from the start (m).
        rotation_drift: largest rotation from the start (degrees).
        touching: (k,) whether each fingertip touches the object at the end.
        normal_forces: (k,) each fingertip's total normal force at the end (N).
        penetration: deepest start penetration of a hand body into the object (m).
        penetrating_body: the geom of that body ("" when none).
    """

    stable: bool
    reason: str
    position_drift: float
    rotation_drift: float
    touching: tuple[bool, ...]
    normal_forces: tuple[float, ...]
    penetration: float = 0.0
    penetrating_body: str = ""


@dataclass(frozen=True)
class DisturbanceOutcome(_Plain):
    """One disturbance, applied from the settled state.

    Attributes:
        name: e.g. "+fx" (a force along +x) or "-tz" (a torque about −z).
        force: (3,) applied force (N), world axes, at the centre of mass.
        torque: (3,) applied torque (N m).
        held: drift stayed under the limits and every fingertip still touches.
        reason: "" when held, else one of :data:`FAILURE_REASONS`.
        position_drift: largest centre-of-mass displacement from the settled pose (m).
        rotation_drift: largest rotation from the settled pose (degrees).
        touching: (k,) fingertips touching at the end.
        duration: simulated time (s; shorter than ramp + hold when it stopped early).
    """

    name: str
    force: tuple[float, float, float]
    torque: tuple[float, float, float]
    held: bool
    reason: str
    position_drift: float
    rotation_drift: float
    touching: tuple[bool, ...]
    duration: float


@dataclass(frozen=True)
class Timings(_Plain):
    """Wall-clock seconds spent: decomposing (0 when cached), building, settling, disturbing,
    replaying under pose noise, and in all."""

    decomposition: float = 0.0
    build: float = 0.0
    settle: float = 0.0
    disturbances: float = 0.0
    replays: float = 0.0
    total: float = 0.0


@dataclass(frozen=True)
class RobustnessResult(_Plain):
    """Replays under pose noise (:class:`~graspqp.physics.settings.PoseNoise`).

    Attributes:
        success_probability: fraction of the replays that succeeded.
        successes: (N,) each replay's verdict.
        translations: (N, 3) each replay's hand translation (m).
        rotations: (N, 3) each replay's hand rotation vector (radians).
        noise: the noise settings.
    """

    success_probability: float
    successes: tuple[bool, ...]
    translations: tuple[tuple[float, float, float], ...]
    rotations: tuple[tuple[float, float, float], ...]
    noise: Any


@dataclass(frozen=True)
class ValidationResult(_Plain):
    """The physical verdict on one grasp.

    Attributes:
        success: the squeeze settled and every disturbance was held.
        status: "held", or the first failure: "penetration", "settle", or "slipped" (a disturbance failed).
        settle: the squeeze and settle outcome.
        disturbances: one outcome per disturbance, in the protocol's order (empty when the
            settle failed: nothing was disturbed).
        contact_distances: (k,) distance of each contact from the collision surface (m):
            0 for a primitive, the decomposition's (or hull's) error for a mesh.
        grip_force: each fingertip's nominal push (N).
        length: the object's characteristic length L (m).
        protocol: the preset's name; protocol_version: :data:`~graspqp.physics.settings.PROTOCOL_VERSION`.
        collision: how the object collided: "primitive", "convex", "hull" or "coacd", and its part count.
        timings: wall-clock seconds.
        robustness: the pose-noise replays, when asked for.
    """

    success: bool
    status: str
    settle: SettleOutcome
    disturbances: tuple[DisturbanceOutcome, ...]
    contact_distances: tuple[float, ...]
    grip_force: float
    length: float
    protocol: str
    protocol_version: int
    collision: str
    collision_parts: int
    timings: Timings = field(default_factory=Timings)
    robustness: RobustnessResult | None = None

    @property
    def held(self) -> dict[str, bool]:
        """{disturbance name: held}."""
        return {outcome.name: outcome.held for outcome in self.disturbances}

    @property
    def failed(self) -> tuple[str, ...]:
        """Names of the disturbances that were not held."""
        return tuple(outcome.name for outcome in self.disturbances if not outcome.held)

    @property
    def max_position_drift(self) -> float:
        """Largest drift over the settle and every disturbance (m)."""
        return max([self.settle.position_drift] + [o.position_drift for o in self.disturbances])

    @property
    def max_rotation_drift(self) -> float:
        """Largest rotation over the settle and every disturbance (degrees)."""
        return max([self.settle.rotation_drift] + [o.rotation_drift for o in self.disturbances])
