"""Missing optional packages give one clear error naming the extra."""

from __future__ import annotations

import sys

import pytest

import graspqp as gq
from graspqp import physics

from .cases import direction, sphere_grasp, waisted_mesh


def test_without_mujoco_validate_names_the_physics_extra(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` fail
    with pytest.raises(physics.PhysicsNotAvailable, match=r"pip install graspqp\[physics\]") as error:
        physics.validate(sphere_grasp(direction(0.0), direction(180.0)), gq.Sphere(0.05, fingertip_radius=0.01))
    assert error.value.package == "mujoco"
    assert isinstance(error.value, gq.GraspQPError) and isinstance(error.value, ImportError)


def test_without_coacd_a_non_convex_mesh_names_the_physics_extra(monkeypatch, tmp_path) -> None:
    monkeypatch.setitem(sys.modules, "coacd", None)
    obj = physics.PhysicsObject.from_mesh(waisted_mesh())
    with pytest.raises(physics.PhysicsNotAvailable, match="coacd"):
        physics.convex_parts(obj, physics.DecompositionSettings(cache_dir=str(tmp_path)))
    # Convex meshes and the hull need no coacd.
    assert physics.convex_parts(obj, physics.DecompositionSettings(mode="never")).method == "hull"


def test_gq_exports_the_physics_entry_points_lazily() -> None:
    assert gq.validate is physics.validate and gq.validate_batch is physics.validate_batch
    assert gq.ValidationResult is physics.ValidationResult
    assert gq.PhysicsNotAvailable is physics.PhysicsNotAvailable
