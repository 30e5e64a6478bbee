"""validate / validate_batch on textbook grasps whose outcome theory knows."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("mujoco")

import graspqp as gq  # noqa: E402
from graspqp import physics  # noqa: E402
from graspqp.errors import GraspQPWarning  # noqa: E402

from .cases import direction, sphere_grasp, waist_grasp  # noqa: E402

DEFAULT = physics.PRESETS["graspqp"]


def test_antipodal_pair_on_a_sphere_holds_every_disturbance(sphere, antipodal) -> None:
    result = physics.validate(antipodal, sphere)
    assert result.success and result.status == "held"
    assert [o.name for o in result.disturbances] == list(physics.DISTURBANCES)
    assert all(o.held for o in result.disturbances)
    assert result.settle.touching == (True, True)
    # The servos press with F = grip_factor m g, less the little the contacts sink in.
    np.testing.assert_allclose(result.settle.normal_forces, result.grip_force, rtol=0.05)
    assert result.protocol == "graspqp" and result.protocol_version == physics.PROTOCOL_VERSION
    assert result.collision == "primitive" and max(result.contact_distances) < 1e-6


def test_two_contacts_on_one_side_push_the_object_away(sphere) -> None:
    result = physics.validate(sphere_grasp(direction(0.0), direction(30.0)), sphere)
    assert not result.success
    assert result.status == "settle" and result.settle.reason in ("drift", "lost_contact")
    assert result.disturbances == ()


def test_a_tilted_pair_holds_with_friction_and_slips_without() -> None:
    # Normals 5° off the fingertip line: held iff tan 5° = 0.087 <= μ.
    sphere = gq.Sphere(0.05, fingertip_radius=0.01)
    tilted = sphere_grasp(direction(0.0, 5.0), direction(180.0, 5.0))
    assert physics.validate(tilted, sphere).success
    slipped = physics.validate(tilted, sphere, replace(DEFAULT, mu=0.05))
    assert not slipped.success and slipped.status == "settle" and slipped.settle.reason == "drift"


def test_three_fingers_at_120_degrees_hold(sphere) -> None:
    result = physics.validate(sphere_grasp(direction(0.0), direction(120.0), direction(240.0)), sphere)
    assert result.success and len(result.settle.touching) == 3


def test_a_body_inside_the_object_fails_the_grasp(sphere) -> None:
    palm = physics.HandBody("palm", "box", [0.01, 0.01, 0.01], np.eye(3), [0.0, 0.0, 0.03])
    result = physics.validate(sphere_grasp(direction(0.0), direction(180.0), bodies=(palm,)), sphere)
    assert not result.success and result.status == "penetration"
    assert result.settle.penetrating_body == "hand_palm" and result.settle.penetration > 0.01
    clear = replace(palm, translation=np.array([0.0, 0.0, 0.07]))  # outside: the grasp holds again
    assert physics.validate(sphere_grasp(direction(0.0), direction(180.0), bodies=(clear,)), sphere).success


def test_the_waisted_solid_holds_at_its_waist_only_with_decomposition(waisted_parts, decomposition) -> None:
    obj, parts = waisted_parts
    assert parts.method == "coacd" and len(parts) > 1
    decomposed = physics.validate(waist_grasp(), obj, decomposition=decomposition)
    assert decomposed.success and decomposed.collision == "coacd"
    assert max(decomposed.contact_distances) < 5e-4
    with pytest.warns(GraspQPWarning, match="collision surface"):
        hull = physics.validate(waist_grasp(), obj, decomposition=replace(decomposition, mode="never"))
    # The convex hull fills the waist: the fingertips start 28 mm deep inside it.
    assert not hull.success and hull.status == "penetration" and hull.collision == "hull"
    assert min(hull.contact_distances) > 0.02


def test_pose_noise_gives_a_success_probability_and_is_seeded(sphere, antipodal) -> None:
    noise = physics.PoseNoise(samples=4, translation=0.002, rotation=3.0, seed=7)
    first = physics.validate(antipodal, sphere, noise=noise)
    again = physics.validate(antipodal, sphere, noise=noise)
    assert first.robustness is not None and len(first.robustness.successes) == 4
    assert 0.0 <= first.robustness.success_probability <= 1.0
    strip = lambda r: {k: v for k, v in r.to_dict().items() if k != "timings"}  # noqa: E731
    assert strip(first) == strip(again)
    other = physics.validate(antipodal, sphere, noise=replace(noise, seed=8))
    assert other.robustness.translations != first.robustness.translations


def test_the_dexgraspbench_preset_applies_six_forces_of_ten_m_newtons(sphere, antipodal) -> None:
    preset = physics.PRESETS["dexgraspbench"]
    result = physics.validate(antipodal, sphere, "dexgraspbench")
    assert result.success and result.protocol == "dexgraspbench"
    assert [o.name for o in result.disturbances] == ["+fx", "-fx", "+fy", "-fy", "+fz", "-fz"]
    force = np.linalg.norm(result.disturbances[0].force)
    assert force == pytest.approx(10.0 * preset.mass)
    assert all(o.duration == pytest.approx(2.0) for o in result.disturbances)
    assert preset.drift_limit(1.0) == 0.05 and preset.max_rotation == 15.0


def test_a_refined_grasp_validates_through_the_lazy_export(sphere) -> None:
    refined = gq.refine(sphere, sphere.sample(2, rng=3))
    assert refined.converged
    result = gq.validate(refined, sphere)
    assert result.success
    # Point contacts (an ellipsoid has ρ = 0) are simulated with fingertips of 0.05 L.
    ellipsoid = gq.Ellipsoid([0.03, 0.04, 0.05])
    on_ellipsoid = gq.refine(ellipsoid, ellipsoid.sample(2, rng=1))
    assert gq.validate(on_ellipsoid, ellipsoid).success


def test_validate_batch_matches_validate_one_by_one(sphere, antipodal) -> None:
    grasps = [antipodal, sphere_grasp(direction(0.0), direction(30.0))]
    calls = []
    batch = physics.validate_batch(grasps, sphere, workers=1, progress=lambda done, total: calls.append((done, total)))
    assert [r.success for r in batch] == [True, False]
    assert calls == [(1, 2), (2, 2)]
    single = [physics.validate(g, sphere) for g in grasps]
    assert [r.settle.position_drift for r in batch] == [r.settle.position_drift for r in single]


def test_validate_batch_in_worker_processes_gives_the_same_verdicts(sphere, antipodal) -> None:
    grasps = [antipodal, sphere_grasp(direction(0.0), direction(30.0))] * 2
    pooled = physics.validate_batch(grasps, sphere, workers=2)
    assert [r.success for r in pooled] == [True, False, True, False]
