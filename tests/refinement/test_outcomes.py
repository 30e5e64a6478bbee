"""Outcomes: budget-end classification, best-iterate bookkeeping, closure only in contact."""

import numpy as np
import pytest

import graspqp as gq
from graspqp.refinement import ClosureSettings, evaluate_closure
from graspqp.refinement.outcomes import STATUSES, BestTracker, classify_budget_end


def _trajectory(steps, jitter):
    base = np.zeros((steps, 2, 3))
    base[:, 0, 0] = jitter * (np.arange(steps) % 2)
    return base


def test_classify_budget_end():
    steps = 300
    flat = np.tile([[0.05, 0.03]], (steps, 1))
    flat[::2] = [0.01, 0.02]
    assert classify_budget_end(flat, _trajectory(steps, 1e-3)) == "oscillating"
    rising = np.stack([np.geomspace(0.01, 1.0, steps)] * 2, axis=1)
    assert classify_budget_end(rising, _trajectory(steps, 0.0)) == "diverging"
    falling = np.stack([np.geomspace(1.0, 1e-3, steps)] * 2, axis=1)
    moving = np.zeros((steps, 2, 3))
    moving[:, 0, 0] = np.linspace(0, 0.1, steps)
    assert classify_budget_end(falling, moving) == "max_steps"


def test_best_tracker_keeps_lowest_feasible():
    tracker = BestTracker(1, touch=1e-3)
    pts = np.zeros((1, 2, 3))
    index, q = np.array([0]), np.zeros((1, 6))
    tracker.offer(0, index, np.array([0.5]), np.array([0.1]), pts, pts, pts, np.zeros((1, 2)), q)
    tracker.offer(1, index, np.array([0.01]), np.array([0.01]), pts, pts, pts, np.array([[0.0, 5e-3]]), q)
    tracker.offer(2, index, np.array([0.2]), np.array([0.1]), pts, pts, pts, np.zeros((1, 2)), q)
    assert tracker.best[0].step == 2 and tracker.best[0].merit == pytest.approx(0.2)
    assert tracker.best[0].in_contact


def test_statuses_are_documented():
    import graspqp.refinement.outcomes as outcomes
    from graspqp.app.schema import STATUSES as SCHEMA_STATUSES

    assert list(STATUSES) == SCHEMA_STATUSES
    for status in STATUSES:
        assert f"``{status}``" in outcomes.__doc__


def test_not_in_contact_is_never_force_closure():
    """A last iterate with a fingertip 6.6 mm inside the object gets no verdict; the best feasible grasp does."""
    surface = gq.Sphere(0.05)
    results = gq.refine_batch(surface, np.array([[[0.05, 0, 0], [-0.05, 0, 0]]] * 2), "exact", closure=None)
    sunk = results[1]
    sunk.final.fingertip_distance = np.array([0.0, -0.0066])
    sunk.final.in_contact = False
    sunk.final.step = sunk.steps + 1  # not the best iterate
    sunk.best = None  # and nothing feasible visited
    evaluate_closure(surface, results, ClosureSettings())
    assert results[0].closure.is_force_closure and results[0].final.closure is results[0].closure
    assert sunk.closure is None and sunk.quality is None
    assert sunk.final.closure is None and not sunk.in_contact


def test_hand_grasp_off_the_surface_reports_no_verdict_at_its_last_iterate():
    """A gripper whose aperture cannot reach: whatever its status, a last iterate off the surface has no verdict."""
    from graspqp.hands import FreeContacts
    from graspqp.limits import default_limits

    sphere = gq.Sphere(0.05)
    hand = FreeContacts(2, aperture_range=(0.0, 0.06))
    start = sphere.project(np.array([[0.04, 0.03, 0.0], [0.04, 0.0, 0.03]]))
    result = gq.refine(sphere, start.ravel(), "exact", hand=hand, limits=default_limits(hand, sphere), max_steps=150)
    final = result.final
    assert final.in_contact == bool(np.max(np.abs(final.fingertip_distance)) <= result.outcome.contact_tolerance)
    if not final.in_contact:
        assert final.closure is None
    if result.best is not None:
        assert np.max(np.abs(result.best.fingertip_distance)) <= result.outcome.contact_tolerance
        assert result.closure is result.best.closure
    else:
        assert result.closure is None
