"""The optional dependencies, imported on first use with one clear error when missing.

``import graspqp.physics`` never needs MuJoCo or coacd; the functions that simulate or
decompose call :func:`import_mujoco` / :func:`import_coacd`, which raise
:class:`~graspqp.physics.errors.PhysicsNotAvailable` naming the extra to install.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import PhysicsNotAvailable

__all__ = ["import_coacd", "import_mujoco"]


def _import(package: str) -> ModuleType:
    try:
        return importlib.import_module(package)
    except ImportError as error:
        raise PhysicsNotAvailable(package, str(error)) from None


def import_mujoco() -> ModuleType:
    """The ``mujoco`` module (MuJoCo ≥ 3.1's Python bindings)."""
    return _import("mujoco")


def import_coacd() -> ModuleType:
    """The ``coacd`` module (approximate convex decomposition), its log quietened."""
    module = _import("coacd")
    if hasattr(module, "set_log_level"):
        module.set_log_level("error")
    return module
