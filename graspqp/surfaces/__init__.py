"""Surfaces a fingertip centre moves on: analytic shapes and offset meshes."""

from .analytic import Box, Cylinder, Ellipsoid, Sphere
from .base import Surface, SurfacePoint, tangent_frame

__all__ = ["Box", "Cylinder", "Ellipsoid", "Sphere", "Surface", "SurfacePoint", "tangent_frame"]
