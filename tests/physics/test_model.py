"""The MuJoCo model of a grasp: what is in it, where the fingertips start, what collides."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from graspqp import physics  # noqa: E402
from graspqp.physics.model import build_model, fingertip_gaps, start_penetration  # noqa: E402

from .cases import direction, sphere_grasp  # noqa: E402

DEFAULT = physics.PRESETS["graspqp"]


def test_the_model_has_a_free_object_and_one_servo_per_finger(sphere, antipodal) -> None:
    sim = build_model(physics.as_object(sphere), antipodal, DEFAULT)
    model = sim.model
    assert model.nu == 2 and model.nbody == 4  # world, object, two fingers
    assert model.body_mass[sim.object_body] == pytest.approx(DEFAULT.mass)
    assert tuple(model.opt.gravity) == (0.0, 0.0, 0.0)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.noslip_iterations == 10
    assert set(model.geom_condim[sim.finger_geoms]) == {4}
    # kp δ = F: the servo pushes with the grip force at the nominal centre.
    assert model.actuator_gainprm[0, 0] * sim.target == pytest.approx(sim.grip_force)
    assert sim.start == pytest.approx(-DEFAULT.approach * 0.05)


def test_gaps_and_start_penetration(sphere) -> None:
    inside = physics.HandBody("palm", "sphere", [0.01], np.eye(3), [0.0, 0.0, 0.045])
    grasp = sphere_grasp(direction(0.0), direction(180.0), bodies=(inside,))
    sim = build_model(physics.as_object(sphere), grasp, DEFAULT)
    data = mujoco.MjData(sim.model)
    np.testing.assert_allclose(fingertip_gaps(sim, data), 0.0, atol=1e-9)
    data.qpos[sim.finger_qpos] = sim.start
    depth, name = start_penetration(sim, data)
    assert name == "hand_palm" and depth == pytest.approx(0.015, abs=1e-6)


def test_a_mesh_object_without_parts_is_refused() -> None:
    import trimesh

    box = physics.PhysicsObject.from_mesh(trimesh.creation.box([0.1, 0.1, 0.1]))
    with pytest.raises(physics.PhysicsError, match="convex parts"):
        build_model(box, sphere_grasp(direction(0.0), direction(180.0)), DEFAULT)
    parts = physics.convex_parts(box)
    sim = build_model(box, sphere_grasp(direction(0.0), direction(180.0)), DEFAULT, parts)
    assert sim.object_geoms.shape == (1,)


def test_a_reposed_model_runs_exactly_like_a_freshly_compiled_one(sphere) -> None:
    from graspqp.physics.model import _MODELS, model_for, repose

    link = physics.HandBody("link1", "box", [0.004, 0.004, 0.02], np.eye(3), [0.07, 0.0, 0.0], finger=0)
    palm = physics.HandBody("palm", "box", [0.02, 0.02, 0.01], np.eye(3), [0.0, 0.0, 0.09])
    first = sphere_grasp(direction(0.0), direction(120.0), direction(240.0), bodies=(link, palm))
    turned = first.moved(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3), np.zeros(3))
    second = sphere_grasp(direction(10.0, 5.0), direction(130.0), direction(250.0, -5.0), bodies=turned.bodies)
    obj = physics.as_object(sphere)
    settings = replace(DEFAULT, disturbances=("+fx", "+tz"))
    _MODELS.clear()
    assert model_for(obj, first, settings) is model_for(obj, second, settings)  # reused, reposed
    reposed = physics.run_protocol(second, obj, None, settings).to_dict()
    _MODELS.clear()
    fresh = physics.run_protocol(second, obj, None, settings).to_dict()
    reposed.pop("timings"), fresh.pop("timings")
    assert reposed == fresh
    with pytest.raises(physics.PhysicsError, match="layout"):
        repose(build_model(obj, first, settings), sphere_grasp(direction(0.0), direction(180.0)))


def test_the_object_turns_about_its_own_centroid_wherever_it_is() -> None:
    cylinder = physics.PhysicsObject.cylinder(0.05, 0.1, center=[0.3, -0.2, 1.0])
    grasp = physics.PhysicsGrasp.from_contacts([[0.35, -0.2, 1.0], [0.25, -0.2, 1.0]], [[1, 0, 0], [-1, 0, 0]], 0.01)
    sim = build_model(cylinder, grasp, DEFAULT)
    data = mujoco.MjData(sim.model)
    mujoco.mj_forward(sim.model, data)
    np.testing.assert_allclose(data.xipos[sim.object_body], [0.3, -0.2, 1.0])
    np.testing.assert_allclose(data.xipos[sim.finger_bodies], grasp.centers)
