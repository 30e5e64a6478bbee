"""Physics fixtures: a sphere and its antipodal grasp, a private decomposition cache, the waisted solid's parts."""

from __future__ import annotations

import pytest

import graspqp as gq
from graspqp import physics

from .cases import RADIUS, RHO, direction, sphere_grasp, waisted_mesh


@pytest.fixture
def sphere() -> gq.Sphere:
    return gq.Sphere(RADIUS, fingertip_radius=RHO)


@pytest.fixture
def antipodal() -> physics.PhysicsGrasp:
    return sphere_grasp(direction(0.0), direction(180.0))


@pytest.fixture(scope="session")
def decomposition(tmp_path_factory) -> physics.DecompositionSettings:
    """CoACD at a coarse threshold (fast) with a cache private to the test session."""
    return physics.DecompositionSettings(threshold=0.05, cache_dir=str(tmp_path_factory.mktemp("physics-cache")))


@pytest.fixture(scope="session")
def waisted_parts(decomposition):
    """The waisted solid and its convex parts (decomposed once per session)."""
    pytest.importorskip("coacd")
    obj = physics.PhysicsObject.from_mesh(waisted_mesh(), name="waisted")
    return obj, physics.convex_parts(obj, decomposition)
