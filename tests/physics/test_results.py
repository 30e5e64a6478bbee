"""Results are typed and turn into plain JSON."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

pytest.importorskip("mujoco")

from graspqp import physics  # noqa: E402



def test_results_round_trip_through_json(sphere, antipodal) -> None:
    result = physics.validate(antipodal, sphere, noise=physics.PoseNoise(samples=2, seed=0))
    data = json.loads(json.dumps(result.to_dict()))
    assert data["success"] is True and data["protocol_version"] == physics.PROTOCOL_VERSION
    assert len(data["disturbances"]) == 12 and data["disturbances"][0]["name"] == "+fx"
    assert data["robustness"]["noise"]["samples"] == 2
    assert set(data["timings"]) == {"decomposition", "build", "settle", "disturbances", "replays", "total"}
    assert result.held["+fx"] and result.failed == ()
    assert result.max_position_drift >= result.disturbances[0].position_drift


def test_a_failed_result_names_what_failed(sphere, antipodal) -> None:
    default = physics.PRESETS["graspqp"]
    beyond_friction = 1.2 * 2.0 * default.mu * default.grip_factor  # tangential load 1.2 x 2 μ F
    result = physics.validate(antipodal, sphere, replace(default, force_factor=beyond_friction, disturbances=("+fx", "+fy")))
    assert not result.success and result.status == "slipped"
    assert result.failed == ("+fy",) and result.held == {"+fx": True, "+fy": False}
    assert result.disturbances[1].reason in physics.results.FAILURE_REASONS
