"""The protocol's phases against Coulomb theory: where an antipodal pair on a sphere starts to slip.

Two fingertips press an antipodal pair with F each (normal force F at both contacts). A
tangential load T is held iff T <= 2 μ F; a torque about the fingertip line iff it is
<= 2 γ F (γ the torsional friction length). The contact settings are chosen so MuJoCo
agrees at 0.8x and 1.2x of each threshold.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("mujoco")

from graspqp import physics  # noqa: E402
from graspqp.physics.model import build_model  # noqa: E402
from graspqp.physics.simulate import Simulation, disturbance_wrench  # noqa: E402

DEFAULT = physics.PRESETS["graspqp"]


@pytest.mark.parametrize("fraction, holds", [(0.8, True), (1.2, False)])
def test_tangential_load_slips_at_two_mu_f(sphere, antipodal, fraction, holds) -> None:
    # F_d = force_factor m g against 2 μ F = 2 μ grip_factor m g.
    settings = replace(DEFAULT, force_factor=fraction * 2.0 * DEFAULT.mu * DEFAULT.grip_factor,
                       disturbances=("+fy", "-fz"))
    result = physics.validate(antipodal, sphere, settings)
    assert result.settle.stable
    assert [o.held for o in result.disturbances] == [holds, holds]
    if not holds:
        assert {o.reason for o in result.disturbances} == {"drift"}


@pytest.mark.parametrize("fraction, holds", [(0.8, True), (1.2, False)])
def test_torque_about_the_fingertip_line_slips_at_two_gamma_f(sphere, antipodal, fraction, holds) -> None:
    # Torque F_d · arm · L against 2 γ F with γ = 0.1 μ L: arm* = 0.2 μ grip_factor / force_factor.
    arm = fraction * 0.2 * DEFAULT.mu * DEFAULT.grip_factor / DEFAULT.force_factor
    result = physics.validate(antipodal, sphere, replace(DEFAULT, torque_arm=arm, disturbances=("+tx",)))
    assert result.disturbances[0].held is holds
    if not holds:
        assert result.disturbances[0].reason == "rotation"


def test_a_force_along_the_fingertip_line_is_held_by_the_finger_stiffness(sphere, antipodal) -> None:
    # Two servos of stiffness kp = F/δ in series with the object: drift = F_d / (2 kp) = F_d δ / (2F).
    result = physics.validate(antipodal, sphere, replace(DEFAULT, disturbances=("+fx",)))
    outcome = result.disturbances[0]
    delta = DEFAULT.compliance * result.length
    expected = DEFAULT.force_factor * delta / (2.0 * DEFAULT.grip_factor)
    assert outcome.held and outcome.position_drift == pytest.approx(expected, rel=0.2)


def test_disturbance_wrenches_follow_the_preset() -> None:
    force, torque = disturbance_wrench("-fy", DEFAULT, 0.05)
    np.testing.assert_allclose(force, [0.0, -DEFAULT.mass * 9.81, 0.0])
    assert not torque.any()
    force, torque = disturbance_wrench("+tz", DEFAULT, 0.05)
    np.testing.assert_allclose(torque, [0.0, 0.0, DEFAULT.mass * 9.81 * DEFAULT.torque_arm * 0.05])


def test_disturbing_before_settling_is_refused(sphere, antipodal) -> None:
    simulation = Simulation(build_model(physics.as_object(sphere), antipodal, DEFAULT), DEFAULT)
    with pytest.raises(RuntimeError, match="squeeze_and_settle"):
        simulation.disturb("+fx")


def test_each_disturbance_starts_from_the_same_settled_state(sphere, antipodal) -> None:
    settings = replace(DEFAULT, disturbances=("+fy", "+fy"))
    first, second = physics.validate(antipodal, sphere, settings).disturbances
    assert first.to_dict() == second.to_dict()


@pytest.mark.parametrize("fraction, holds", [(0.8, True), (1.2, False)])
def test_a_force_at_the_centre_of_mass_off_the_fingertip_line_twists_at_two_gamma_f_over_d(fraction, holds) -> None:
    # A cylinder pinched across its axis at d = 0.07 m below its centre of mass, far from the
    # world origin: F_d (perpendicular to the fingertip line) twists it about that line once
    # F_d d > 2 γ F.
    centre = np.array([0.3, -0.2, 1.0])
    cylinder = physics.PhysicsObject.cylinder(0.05, 0.1, center=centre)
    d = 0.07
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    grasp = physics.PhysicsGrasp.from_contacts(centre + 0.05 * normals - [0.0, 0.0, d], normals, 0.0125)
    length = cylinder.characteristic_length
    grip = DEFAULT.grip_factor * DEFAULT.mass * 9.81
    threshold = 2.0 * DEFAULT.torsion_length(length) * grip / d
    settings = replace(DEFAULT, force_factor=fraction * threshold / (DEFAULT.mass * 9.81), disturbances=("-fy",))
    outcome = physics.validate(grasp, cylinder, settings).disturbances[0]
    assert outcome.held is holds
