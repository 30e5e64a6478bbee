"""Recorded three-contact hard cases on bundled scans (issue 13): free contacts not held in creases, no shaking stall.

The starts are the fingertips of ``settled_starts(surface, barrett_hand(3), 10, 0, table_height=...)``
(what benchmarks/three_contacts.py compares the hand with), ρ = 0.0125 m, exact law, 800 steps.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.closure import ClosureSettings
from graspqp.refinement import crease_contacts
from graspqp.refinement.crease_contacts import FREE_CREASE_CONTACTS, SheetMemory
from graspqp.refinement.step_rule import ProgressTrust

HARD = ClosureSettings(mu=0.5, contact="hard", edges=8)
BLEACH_1 = [[0.05286608458620534, -0.009201417982319812, 0.21898162118760434],
            [-0.03333038477638616, -0.02712225617517371, 0.17096928715538548],
            [-0.011010063863120208, 0.0343261276595014, 0.21537920970826957]]
CRACKER_2 = [[0.0361078952981657, 0.08815367729987139, 0.14671101731572064],
             [0.028376151093993548, -0.091301210075621, 0.2122755520467029],
             [-0.046436672049375356, 0.017311840217560527, 0.173886303137412]]


@pytest.mark.parametrize(("name", "start", "most"), [("bleach_cleanser", BLEACH_1, 400), ("cracker_box", CRACKER_2, 550)])
def test_three_free_contacts_converge_in_hard_force_closure(name, start, most):
    surface = gq.load_surface(name, fingertip_radius=0.0125)
    result = gq.refine_batch(surface, np.array([start]), "exact", max_steps=800, closure=HARD)[0]
    assert result.status == "converged" and result.outcome.escapes == 0 and result.steps <= most
    assert max(result.force_error, result.moment_error) <= 1e-4
    assert result.closure.is_force_closure


def test_holding_three_free_contacts_in_pockets_stalls_them(monkeypatch):
    """The same start with its contacts held (the two-contact treatment): pockets freeze all three
    (zero displacement, a stall), 12 escapes later still not converged."""
    monkeypatch.setattr(crease_contacts, "FREE_CREASE_CONTACTS", 3)
    surface = gq.load_surface("bleach_cleanser", fingertip_radius=0.0125)
    result = gq.refine_batch(surface, np.array([BLEACH_1]), "exact", max_steps=800, closure=None)[0]
    assert result.status != "converged" and result.outcome.escapes == 12


def test_only_free_grasps_beyond_two_contacts_skip_the_holding():
    surface = gq.Sphere(1.0, fingertip_radius=0.1)
    assert FREE_CREASE_CONTACTS == 2
    assert SheetMemory(1, 2, surface, 1e-3, free=True).holds
    assert not SheetMemory(1, 3, surface, 1e-3, free=True).holds
    assert SheetMemory(1, 3, surface, 1e-3, free=False).holds  # a hand keeps its treatment


@pytest.mark.parametrize("count", [2, 3])
def test_shaking_stalls_two_contacts_only(count):
    """Contacts going back and forth for 120 iterations across creases without progress: two contacts
    are stalled as shaking (after the 80-iteration window), three are not (τ is halved instead)."""
    rule = ProgressTrust()
    rule.start(1, 1e-4, 1e-3)
    index = np.array([0])
    stalled_at = None
    for step in range(120):
        points = np.zeros((1, count, 3))
        points[0, :, 0] = 1e-3 * (step % 2) + 1e-6 * step
        rule.observe(index, np.array([1e-3]), points)
        rule.decide(index, np.array([[0.5, 0.5]]), np.array([[0.5, 0.5]]))
        rule.crossed(index, np.array([True]))
        if stalled_at is None and rule.stalled(index)[0]:
            stalled_at = step
    if count == 2:
        assert stalled_at is not None and 80 <= stalled_at < 100
    else:
        assert stalled_at is None and rule.progress[0] == 0.5
