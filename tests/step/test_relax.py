"""The two-phase relaxation: a row violated at the start gives way by exactly its slack."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import FreeContacts
from graspqp.limits import ApertureLimit, StepLimit
from graspqp.step import build_relaxation, build_step, relaxed_step, solve_step


def test_aperture_violated_at_start_is_softened_and_reported(sense):
    """Starting wider than a_max: the QP stays feasible with a slack and closes the gap."""
    sphere = gq.Sphere(0.05)
    hand = FreeContacts(2, aperture_range=(0.0, 0.06))
    start = sphere.project(np.array([[0.05, 0.0, 0.0], [-0.05, 0.01, 0.0]]))
    surface_point, desired = sense(sphere, hand, start.ravel(), law="exact")
    limits = [StepLimit(0.004), ApertureLimit()]
    problem, metadata = build_step(hand, start.ravel(), surface_point, desired, limits)
    assert metadata.soft_rows == (metadata.constraint.labels.index("aperture:max"),)
    assert problem.n == hand.dof
    relaxation, mapping = build_relaxation(problem, metadata)
    assert relaxation.n == hand.dof + 1 and mapping.labels == ("aperture:max",)
    outcome = solve_step(problem, metadata)
    # The step limits allow closing by at most 2·0.004·√3 per step: not enough for 4 cm.
    assert outcome.slack["aperture:max"] > 0
    # Each contact moves at most 4 mm per coordinate: the gap closes by 8 mm or a little more.
    closed = hand.aperture(start.ravel()) - hand.aperture(hand.integrate(start.ravel(), outcome.dq))
    assert 0.0079 <= closed <= 2 * 0.004 * np.sqrt(3)
    # The reported slack is how far the row had to give: the linearized row is met with it.
    row = metadata.constraint.labels.index("aperture:max")
    excess = metadata.constraint.G[row] @ outcome.dq - metadata.constraint.h[row]
    assert excess == pytest.approx(outcome.slack["aperture:max"], rel=1e-6)
    relaxed = relaxed_step(problem, metadata, [outcome.slack["aperture:max"]])
    assert metadata.constraint.G[row] @ outcome.dq <= relaxed.h[row] + 1e-12
