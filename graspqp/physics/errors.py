"""Exceptions of the physics validation (both are :class:`~graspqp.errors.GraspQPError`)."""

from __future__ import annotations

from ..errors import GraspQPError

__all__ = ["PHYSICS_EXTRA", "PhysicsError", "PhysicsNotAvailable"]

#: The install command that brings in every optional dependency of :mod:`graspqp.physics`.
PHYSICS_EXTRA = "pip install graspqp[physics]"


class PhysicsNotAvailable(GraspQPError, ImportError):
    """A package the physics validation needs (MuJoCo, or coacd for non-convex meshes) is missing.

    Attributes:
        package: the import name that failed ("mujoco", "coacd").
        reason: the ImportError's message.
    """

    def __init__(self, package: str, reason: str) -> None:
        super().__init__(
            f"graspqp.physics needs the {package!r} package, which could not be imported ({reason}); "
            f"install the physics extra: {PHYSICS_EXTRA}"
        )
        self.package = package
        self.reason = reason


class PhysicsError(GraspQPError):
    """MuJoCo refused the model built for a grasp, or the simulation became unstable.

    Attributes:
        stage: where it happened ("compile", "simulate").
    """

    def __init__(self, message: str, stage: str) -> None:
        super().__init__(message)
        self.stage = stage
