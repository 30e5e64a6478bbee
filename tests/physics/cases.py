"""Textbook grasps for the physics tests: a sphere touched along given directions, a waisted solid."""

from __future__ import annotations

import math

import numpy as np

from graspqp import physics

RADIUS = 0.05
RHO = 0.01


def direction(azimuth: float, elevation: float = 0.0) -> np.ndarray:
    """Unit vector at ``azimuth`` degrees about z and ``elevation`` degrees above the xy-plane."""
    a, e = math.radians(azimuth), math.radians(elevation)
    return np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])


def sphere_grasp(*directions: np.ndarray, bodies=()) -> physics.PhysicsGrasp:
    """Fingertips of radius RHO touching the RADIUS sphere at the origin along ``directions``."""
    normals = np.array(directions)
    return physics.PhysicsGrasp.from_contacts(RADIUS * normals, normals, RHO, bodies=bodies)


def waisted_mesh():
    """Two discs (radius 40 mm, 40 mm tall) joined by a 12 mm-radius, 30 mm-tall waist (a solid of revolution)."""
    import trimesh

    profile = np.array([[0.0, -0.055], [0.04, -0.055], [0.04, -0.015], [0.012, -0.015],
                        [0.012, 0.015], [0.04, 0.015], [0.04, 0.055], [0.0, 0.055]])
    return trimesh.creation.revolve(profile, sections=32)


def waist_grasp(rho: float = 0.008) -> physics.PhysicsGrasp:
    """An antipodal pair on the waist (radius 12 mm; the revolved polygon has vertices on ±x)."""
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    return physics.PhysicsGrasp.from_contacts(0.012 * normals, normals, rho)
