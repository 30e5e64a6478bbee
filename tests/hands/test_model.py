"""ModelHand: the same hand from URDF and MJCF, Jacobians against finite differences,
couplings honoured, joint limits as rows, clear errors."""

from __future__ import annotations

import builtins
import warnings

import numpy as np
import pytest

pytest.importorskip("mujoco")

from graspqp.errors import GraspQPWarning, HandModelError, HandsNotAvailable, InvalidInputError
from graspqp.hands.model import ModelHand
from graspqp.limits import JointLimit, StepLimit
from graspqp.solvers import make_solver
from graspqp.step import StepSettings, take_step
from tests.conftest import finite_difference_jacobian
from tests.hands import small_hand


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return small_hand.write(tmp_path_factory.mktemp("hand"))


@pytest.fixture(scope="module")
def hands(files):
    urdf, mjcf = files
    return ModelHand(urdf, ["tip1", "tip2"], 0.008), ModelHand(mjcf, ["tip1", "tip2"], 0.008)


def _configurations(hand, count=4, seed=0):
    rng = np.random.default_rng(seed)
    return [hand.configuration(rng.normal(size=3) * 0.1, rng.normal(size=3), rng.uniform(-0.2, 1.0, size=2))
            for _ in range(count)]


def test_urdf_and_mjcf_give_the_same_fingertips_and_jacobians(hands):
    from_urdf, from_mjcf = hands
    assert from_urdf.coordinate_names == from_mjcf.coordinate_names
    for q in _configurations(from_urdf):
        np.testing.assert_allclose(from_urdf.fingertips(q), from_mjcf.fingertips(q), atol=1e-12)
        np.testing.assert_allclose(from_urdf.jacobian(q), from_mjcf.jacobian(q), atol=1e-12)


@pytest.mark.parametrize("which", [0, 1])
def test_fingertip_jacobian_matches_finite_differences(hands, which):
    hand = hands[which]
    for q in _configurations(hand, seed=which):
        analytic = hand.jacobian(q)
        numeric = finite_difference_jacobian(hand.fingertips, q, dimension=hand.dof, step=hand.integrate)
        assert np.abs(analytic - numeric).max() <= 1e-6 * np.abs(analytic).max()


def test_body_point_jacobians_match_finite_differences(hands):
    hand = hands[1]
    q = _configurations(hand, 1, seed=3)[0]
    for body in hand.bodies(q, include_fingertips=True):
        point = body.vertices()[-1]
        local = np.linalg.solve(body.rotation, point - body.translation)

        def moved(x, name=body.name, local=local):
            posed = next(b for b in hand.bodies(x, include_fingertips=True) if b.name == name)
            return posed.translation + posed.rotation @ local

        analytic = hand.point_jacobian(q, body.name, point)
        numeric = finite_difference_jacobian(moved, q, dimension=hand.dof, step=hand.integrate)
        assert np.abs(analytic - numeric).max() <= 1e-6 * max(1.0, np.abs(analytic).max()), body.name


def test_mimic_joints_are_honoured_and_bound_their_driver(hands):
    for hand in hands:
        assert hand.dof == 8  # wrist + two independent joints: the mimic joints are reduced away
        assert hand.description.couplings == ["j1b = 0.1 + 0.5·j1a", "j2b = 0.1 + 0.5·j2a"]
        values = hand.joint_values(hand.configuration(joints=(0.4, -0.1)))
        assert values["j1b"] == pytest.approx(0.3) and values["j2b"] == pytest.approx(0.05)
        # j*b >= 0 bounds j*a below at -0.2 (its own range says -0.6).
        np.testing.assert_allclose(hand.lower[6:], [-0.2, -0.2])
        np.testing.assert_allclose(hand.upper[6:], [1.0, 1.0])
        assert hand.description.bound_sources[0] == ("j1b", "j1a")


def test_joint_limits_bind_and_are_reported(hands):
    hand = hands[1]
    q = hand.configuration(joints=(0.99, 0.0))
    x = hand.fingertips(q)
    # Ask fingertip 1 to curl further in (along +x) than its joint allows.
    desired = np.zeros((2, 3))
    desired[0] = [0.01, 0.0, 0.0]
    outcome = take_step(hand, q, np.tile([0.0, 0.0, 1.0], (2, 1)), np.zeros(2), desired,
                        [JointLimit(), StepLimit(length=0.01, angle=0.05)], StepSettings(), make_solver(None))
    assert "joint:j1a:max" in outcome.binding
    after = hand.integrate(q, outcome.dq)
    assert hand.within_bounds(after, tol=1e-9)
    assert np.isfinite(x).all()


def _mjcf_with(files, tmp_path, old, new):
    text = files[1].read_text().replace(old, new)
    path = tmp_path / "variant.xml"
    path.write_text(text)
    return path


def test_a_nonlinear_coupling_is_an_error_or_a_loud_warning(files, tmp_path):
    path = _mjcf_with(files, tmp_path, 'polycoef="0.1 0.5 0 0 0"/>\n    <joint joint1="j2b"',
                      'polycoef="0.1 0.5 0.2 0 0"/>\n    <joint joint1="j2b"')
    with pytest.raises(HandModelError, match="nonlinear"):
        ModelHand(path, ["tip1", "tip2"], 0.008)
    with pytest.warns(GraspQPWarning, match="NOT MODELLED"):
        ModelHand(path, ["tip1", "tip2"], 0.008, strict=False)


def test_a_connect_equality_is_not_dropped_silently(files, tmp_path):
    path = _mjcf_with(files, tmp_path, "</equality>", '<connect body1="dist1" body2="dist2" anchor="0 0 0"/></equality>')
    with pytest.raises(HandModelError, match="connect equality"):
        ModelHand(path, ["tip1", "tip2"], 0.008)


def test_bad_models_give_clear_errors(files, tmp_path):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body><joint type='hinge'/></worldbody></mujoco>")
    with pytest.raises(HandModelError, match="does not load"):
        ModelHand(broken, ["a", "b"])
    with pytest.raises(HandModelError, match="no such file"):
        ModelHand(tmp_path / "missing.urdf", ["a", "b"])
    with pytest.raises(HandModelError, match="unknown fingertip 'nail'.*tip1"):
        ModelHand(files[1], ["tip1", "nail"], 0.008)
    with pytest.raises(HandModelError, match="at least two"):
        ModelHand(files[1], ["tip1"], 0.008)
    with pytest.raises(HandModelError, match="fingertip_radius"):
        ModelHand(files[1], ["tip1", "tip2"])  # bodies carry no radius
    assert ModelHand(files[1], "site1,site2").fingertip_radius == pytest.approx(0.008)
    with pytest.raises(InvalidInputError):
        ModelHand(files[1], "site1,site2").jacobian(np.zeros(3))


def test_missing_mujoco_names_the_extra(files, monkeypatch):
    real_import = builtins.__import__

    def refuse(name, *args, **kwargs):
        if name == "mujoco":
            raise ImportError("No module named 'mujoco'")
        return real_import(name, *args, **kwargs)

    import importlib

    monkeypatch.setattr(importlib, "import_module", lambda name: refuse(name))
    with pytest.raises(HandsNotAvailable, match=r"pip install graspqp\[hands\]"):
        ModelHand(files[1], ["tip1", "tip2"], 0.008)


def test_integrate_and_difference_are_inverse(hands):
    hand = hands[0]
    q0, q1 = _configurations(hand, 2, seed=5)
    np.testing.assert_allclose(hand.integrate(q0, hand.difference(q1, q0)), q1, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(hand.bodies(q0)) == 5


def test_fixed_joints_lock_a_joint_and_its_followers(files):
    hand = ModelHand(files[1], ["tip1", "tip2"], 0.008, fixed_joints={"j1a": 0.3})
    assert hand.coordinate_names[6:] == ("j2a",)
    values = hand.joint_values(hand.configuration(joints=(0.2,)))
    assert values["j1a"] == pytest.approx(0.3) and values["j1b"] == pytest.approx(0.25)
    with pytest.raises(HandModelError, match="fixed joint 'nope'"):
        ModelHand(files[1], ["tip1", "tip2"], 0.008, fixed_joints={"nope": 0.0})


def test_from_contacts_places_a_two_contact_hand(hands):
    hand = hands[1]
    p1, p2 = np.array([0.0, 0.0, 0.2]), np.array([0.05, 0.01, 0.2])
    q = hand.from_contacts(p1, p2, approach=(0.0, 0.0, -1.0))
    np.testing.assert_allclose(hand.fingertips(q), [p1, p2], atol=1e-9)
    assert hand.within_bounds(q)
    with pytest.raises(InvalidInputError, match="cannot be"):
        hand.from_contacts(p1, p1 + [1.0, 0.0, 0.0])


def test_batched_point_gradients_equal_mujoco_point_jacobians(hands):
    from graspqp.hands import barrett_hand

    for hand in (hands[0], barrett_hand(3)):
        q = _configurations(hand, 1, seed=9)[0] if hand is hands[0] else hand.configuration(
            (0.1, 0.0, 0.2), (0.4, -0.3, 0.2), (0.5, 0.3, 0.9, 1.2))
        rng = np.random.default_rng(1)
        bodies = hand.bodies(q, include_fingertips=True)
        names = [body.name for body in bodies]
        points = np.array([body.vertices()[0] for body in bodies])
        normals = rng.normal(size=(len(bodies), 3))
        expected = np.array([n @ hand.point_jacobian(q, name, w) for name, w, n in zip(names, points, normals)])
        np.testing.assert_allclose(hand.point_gradients(q, names, points, normals), expected, atol=1e-12)


def test_a_urdf_with_package_meshes_loads_and_its_mesh_becomes_a_bounding_box(files, tmp_path):
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box(extents=(0.02, 0.01, 0.04)).export(tmp_path / "meshes" / "link.stl")
    text = files[0].read_text().replace(
        '<collision><origin xyz="0 0 0.025"/><geometry><box size="0.012 0.012 0.04"/></geometry></collision></link>\n'
        '  <link name="dist1">',
        '<collision><origin xyz="0 0 0.025"/><geometry><mesh filename="package://small_hand/meshes/link.stl"/>'
        '</geometry></collision></link>\n  <link name="dist1">', 1)
    assert "package://" in text
    path = tmp_path / "mesh_hand.urdf"
    path.write_text(text)
    hand = ModelHand(path, ["tip1", "tip2"], 0.008)
    q = hand.configuration()
    meshes = [body for body in hand.bodies(q) if body.name.startswith("prox1")]
    assert len(meshes) == 1 and meshes[0].shape == "box"
    np.testing.assert_allclose(np.sort(meshes[0].size), [0.01, 0.02, 0.04], atol=1e-9)
    missing = tmp_path / "missing_mesh.urdf"
    missing.write_text(text.replace("link.stl", "nothing.stl"))
    with pytest.raises(HandModelError, match="mesh file .*nothing.stl.* not found"):
        ModelHand(missing, ["tip1", "tip2"], 0.008)
