"""Surfaces a fingertip centre moves on: analytic shapes and offset meshes."""

from .analytic import AnalyticSurface, Box, Cylinder, Ellipsoid, Sphere
from .base import Surface, SurfacePoint, tangent_frame
from .offset import OffsetSurface

__all__ = ["AnalyticSurface", "Box", "Cylinder", "Ellipsoid", "OffsetSurface", "Sphere", "Surface", "SurfacePoint", "tangent_frame"]
