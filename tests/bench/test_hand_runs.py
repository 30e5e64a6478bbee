"""The model-hand fields of the experiment summaries: joint ranges, couplings, binding joint limits."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

import graspqp as gq
from graspqp.bench import hand_run_fields
from graspqp.hands import barrett_hand


def test_hand_run_fields_report_joints_and_real_fingertips():
    hand = barrett_hand(2)
    sphere = gq.Sphere(0.04, fingertip_radius=hand.fingertip_radius)
    start = hand.from_contacts([0.0, -0.0525, 0.0], [0.02, 0.049, 0.0], approach=(0.0, 0.0, -1.0))
    results = gq.refine_batch(sphere, start[None], "approximate", hand=hand, max_steps=200, closure=None)
    fields = hand_run_fields(hand, sphere, results)
    assert fields["joint_limit_violation"] == 0.0
    assert fields["coupling_residual"] <= 1e-12
    assert isinstance(fields["joint_binding"], dict)
    assert len(fields["real_fingertip_gap"]["median"]) == 3  # fingers 1, 2 (the virtual finger) and 3
    # A configuration outside a coupled joint's range shows as a violation.
    q = results[0].configuration
    bad = q.copy()
    bad[:, 6] = 2.6  # f1_flex beyond 2.443 rad (and its distal joint beyond 0.838)
    outside = hand_run_fields(hand, sphere, [type("R", (), {"configuration": bad, "step_records": results[0].step_records})()])
    assert outside["joint_limit_violation"] == pytest.approx(2.6 - 2.44346, abs=1e-4)
