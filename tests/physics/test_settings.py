"""Protocol settings: presets, version, and validation of every number."""

from __future__ import annotations

from dataclasses import replace

import pytest

from graspqp import physics
from graspqp.errors import InvalidInputError, UnknownNameError


def test_presets_and_names() -> None:
    assert physics.get_preset(None) is physics.PRESETS["graspqp"]
    assert physics.get_preset("default") is physics.PRESETS["graspqp"]
    dex = physics.get_preset("dexgraspbench")
    assert dex.disturbances == ("+fx", "-fx", "+fy", "-fy", "+fz", "-fz")
    assert dex.hold == 2.0 and dex.ramp == 0.0 and dex.mu == 0.6 and dex.torsion == 0.02
    assert dex.force_factor * 9.81 == pytest.approx(10.0)
    assert isinstance(physics.PROTOCOL_VERSION, int) and physics.PROTOCOL_VERSION >= 1
    with pytest.raises(UnknownNameError, match="dexgraspbench"):
        physics.get_preset("isaac")
    with pytest.raises(InvalidInputError):
        physics.get_preset(3)


def test_lengths_scale_with_the_object_unless_absolute() -> None:
    default = physics.PRESETS["graspqp"]
    assert default.drift_limit(0.2) == pytest.approx(0.02)
    assert default.torsion_length(0.2) == pytest.approx(0.1 * 0.5 * 0.2)
    assert replace(default, max_drift_absolute=0.05).drift_limit(0.2) == 0.05
    assert replace(default, torsion=0.003).torsion_length(0.2) == 0.003


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"mass": 0.0}, "mass"),
        ({"mu": -0.1}, "mu"),
        ({"hold": float("nan")}, "hold"),
        ({"max_drift_absolute": -1.0}, "max_drift_absolute"),
        ({"disturbances": ("+fx", "+fw")}, "disturbance"),
    ],
)
def test_bad_settings_are_refused(changes, match) -> None:
    with pytest.raises(InvalidInputError, match=match):
        replace(physics.PRESETS["graspqp"], **changes)


def test_contact_and_noise_settings_are_checked() -> None:
    with pytest.raises(InvalidInputError, match="condim"):
        physics.ContactSettings(condim=5)
    with pytest.raises(InvalidInputError, match="timesteps"):
        physics.ContactSettings(timestep=0.005)
    with pytest.raises(InvalidInputError, match="samples"):
        physics.PoseNoise(samples=0)
    with pytest.raises(InvalidInputError, match="rotation"):
        physics.PoseNoise(rotation=-1.0)
