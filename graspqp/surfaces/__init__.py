"""Surfaces a fingertip centre moves on: analytic shapes and offset meshes."""

from .analytic import Box, Cylinder, Ellipsoid, Sphere
from .base import Surface, SurfacePoint, tangent_frame
from .offset import OffsetSurface

__all__ = ["Box", "Cylinder", "Ellipsoid", "OffsetSurface", "Sphere", "Surface", "SurfacePoint", "tangent_frame"]
