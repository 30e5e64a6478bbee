"""Results are typed and turn into plain JSON."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("mujoco")

from graspqp import physics  # noqa: E402

from .cases import direction, sphere_grasp  # noqa: E402


def test_results_round_trip_through_json(sphere, antipodal) -> None:
    result = physics.validate(antipodal, sphere, noise=physics.PoseNoise(samples=2, seed=0))
    data = json.loads(json.dumps(result.to_dict()))
    assert data["success"] is True and data["protocol_version"] == physics.PROTOCOL_VERSION
    assert len(data["disturbances"]) == 12 and data["disturbances"][0]["name"] == "+fx"
    assert data["robustness"]["noise"]["samples"] == 2
    assert set(data["timings"]) == {"decomposition", "build", "settle", "disturbances", "replays", "total"}
    assert result.held["+fx"] and result.failed == ()
    assert result.max_position_drift >= result.disturbances[0].position_drift


def test_a_failed_result_names_what_failed(sphere) -> None:
    result = physics.validate(sphere_grasp(direction(0.0, 20.0), direction(180.0)), sphere)
    assert not result.success and result.status == "slipped"
    assert result.failed and all(name in physics.DISTURBANCES for name in result.failed)
    assert all(o.reason in physics.results.FAILURE_REASONS for o in result.disturbances if not o.held)
