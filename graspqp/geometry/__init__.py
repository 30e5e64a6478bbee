"""Shapes and meshes that know nothing of grasping: analytic solids, the box-vs-solid
distance polish, mesh files and repair, and SO(3) helpers.

Imports only ``graspqp._linalg``, ``graspqp._validate`` and ``graspqp.errors`` (and
numpy, scipy, trimesh), so every other package may build on it.
"""

from .solids import BoxSolid, CylinderSolid, EllipsoidSolid, Solid, SphereSolid

__all__ = ["BoxSolid", "CylinderSolid", "EllipsoidSolid", "Solid", "SphereSolid"]
