"""Shapes and meshes that know nothing of grasping: analytic solids, the box-vs-solid
distance polish, mesh files and repair, and SO(3) helpers.

Imports only ``graspqp._linalg``, ``graspqp._validate`` and ``graspqp.errors`` (and
numpy, scipy, trimesh), so every other package may build on it.

The solids are loaded on first use, so that :mod:`graspqp.geometry.bundled` (the bundled
mesh names, which ``mesh-grasp --help`` lists) costs no numpy.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["BoxSolid", "CylinderSolid", "EllipsoidSolid", "Solid", "SphereSolid"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        value = getattr(importlib.import_module(".solids", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'graspqp.geometry' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
