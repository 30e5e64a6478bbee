"""Step rules (graspqp.refinement.step_rule) and the loop under them on analytic and mesh surfaces."""

import numpy as np
import pytest
import trimesh

import graspqp as gq
from graspqp.errors import InvalidInputError, UnknownNameError
from graspqp.refinement import free_contact_starts
from graspqp.refinement.step_rule import FixedStep, ProgressTrust, get_step_rule


def test_get_step_rule_names():
    assert isinstance(get_step_rule("trust"), ProgressTrust)
    assert isinstance(get_step_rule("fixed"), FixedStep)
    hand_rule = get_step_rule("trust", hand=True, max_steps=50)
    assert hand_rule.window == 51 and hand_rule.oscillation_window == 51 and hand_rule.smooth_window == 51
    with pytest.raises(UnknownNameError):
        get_step_rule("nope")
    with pytest.raises(InvalidInputError):
        ProgressTrust(improvement=1.5)
    with pytest.raises(UnknownNameError):
        gq.refine_batch(gq.Sphere(1.0), [[1.0, 0, 0], [-1.0, 0, 0]], step_rule="filter")
    with pytest.raises(InvalidInputError):
        gq.refine_batch(gq.Sphere(1.0), [[1.0, 0, 0], [-1.0, 0, 0]], escapes=-1)


def test_progress_trust_shrinks_without_progress_and_stalls():
    """A rough grasp (its moves crossed a crease) loses τ after ``window`` iterations without Φ halving."""
    rule = ProgressTrust(window=3, min_scale=0.3)
    rule.start(1, 1e-4)
    index = np.array([0])
    pair = np.array([[0.5, 0.5]])
    rule.crossed(index, np.array([True]))
    scales = []
    for _ in range(7):
        rule.decide(index, pair, pair)
        scales.append(float(rule.scale[0]))
    # The first call sets the mark; three more without a halving of Φ shrink τ.
    assert scales[2] == 1.0 and scales[3] == 0.5 and scales[6] == 0.25
    assert rule.stalled(index)[0]
    rule.restart(0)
    assert rule.scale[0] == 1.0 and not rule.stalled(index)[0]


def test_progress_trust_is_patient_with_a_smooth_flow():
    """No crease crossed, no reversed move, the law's move ≈ h·L·Φ: τ is kept for ``smooth_window``
    iterations; the same grasp barely moving (a near-stationary point of the law) is rough."""
    rule = ProgressTrust(window=3, smooth_window=8)
    rule.start(2, 1e-4, unit=1.0)
    index, pair = np.array([0, 1]), np.array([[0.5, 0.5], [0.5, 0.5]])
    for step in range(9):
        points = np.array([[[step * 1e-3, 0, 0], [0, 0, 0]], [[step * 1e-3, 0, 0], [0, 0, 0]]])
        rule.observe(index, np.array([0.5, 1e-4]), points)
        rule.decide(index, pair, pair)
        if step == 4:
            assert rule.scale[0] == 1.0 and rule.scale[1] == 0.5
    assert rule.scale[0] == 0.5


def test_progress_trust_reversing_moves_are_rough():
    rule = ProgressTrust(window=3, smooth_window=50)
    rule.start(1, 1e-4)
    index, pair = np.array([0]), np.array([[0.5, 0.5]])
    for step in range(5):
        rule.observe(index, np.array([0.5]), np.array([[[(step % 2) * 1e-3, 0, 0], [0, 0, 0]]]))
        rule.decide(index, pair, pair)
    assert rule.scale[0] == 0.5


def test_progress_trust_rejects_sinking_trials_and_recovers():
    rule = ProgressTrust()
    rule.start(1, 1e-4)
    index, pair = np.array([0]), np.array([[0.5, 0.5]])
    assert not rule.decide(index, pair, pair, np.array([0.0]), np.array([1e-3]))[0]
    assert rule.scale[0] == 0.5
    assert rule.decide(index, pair, pair, np.array([0.0]), np.array([1e-4]))[0]
    assert rule.scale[0] == 1.0
    # Strict bound: a trial past 0.5 mm is rejected even from an iterate just below it ...
    assert not rule.decide(index, pair, pair, np.array([4.9e-4]), np.array([5.08e-4]))[0]
    # ... and a start deeper than the bound may only get shallower.
    assert rule.decide(index, pair, pair, np.array([2e-3]), np.array([1.5e-3]))[0]
    assert not rule.decide(index, pair, pair, np.array([2e-3]), np.array([2e-3]))[0]


@pytest.mark.parametrize("law", ["exact", "approximate", "switching"])
def test_trust_rule_leaves_experiment1_runs_unchanged(law, monkeypatch):
    """On the ellipsoid Φ halves at least every 80 iterations: τ stays 1, the runs are bit-identical.

    Both runs take the numpy loop (the compiled fixed-step loop agrees with it to 1e-12,
    tests/refinement/test_compiled_free.py), so the two rules are compared bit for bit.
    """
    surface = gq.Ellipsoid((1.0, 2.0, 3.0))
    starts = surface.sample(20, rng=0).reshape(10, 2, 3)
    monkeypatch.setenv("GRASPQP_NO_JIT", "1")
    plain = gq.refine_batch(surface, starts, law, closure=None, step_rule="fixed")
    trusted = gq.refine_batch(surface, starts, law, closure=None, step_rule="trust")
    for a, b in zip(plain, trusted):
        assert b.status == "converged" and a.steps == b.steps
        np.testing.assert_array_equal(a.history, b.history)
        np.testing.assert_array_equal(a.points, b.points)
        assert b.outcome.step_rule == "trust" and a.outcome.step_rule == "fixed"
        assert b.outcome.accepted_steps == b.steps and b.outcome.escapes == 0
        assert b.best is not None and b.best.step == b.steps


@pytest.mark.parametrize("law", ["approximate", "switching"])
def test_trust_keeps_slow_three_contact_tails_and_defaults_by_surface(law, monkeypatch):
    """Three-contact ellipsoid runs decay slowly (Φ halves only every ~400 iterations): a smooth
    flow, so τ stays 1 and trust's runs are the fixed step's, bit for bit. The default is the
    fixed step for free contacts on an ellipsoid (it runs compiled) and trust on a mesh."""
    surface = gq.Ellipsoid((1.0, 2.0, 3.0))
    starts = free_contact_starts(surface, 6, 3, 1)
    default = gq.refine_batch(surface, starts, law, closure=None)
    monkeypatch.setenv("GRASPQP_NO_JIT", "1")
    trusted = gq.refine_batch(surface, starts, law, closure=None, step_rule="trust")
    fixed = gq.refine_batch(surface, starts, law, closure=None, step_rule="fixed")
    for a, b, c in zip(trusted, fixed, default):
        assert a.outcome.step_rule == "trust" and a.converged and a.outcome.escapes == 0
        assert c.outcome.step_rule == "fixed" and c.steps == b.steps
        assert a.steps == b.steps
        np.testing.assert_array_equal(a.history, b.history)
    assert np.median([a.steps for a in trusted]) > 500
    mesh = _box()
    (result,) = gq.refine_batch(mesh, mesh.sample(2, rng=0)[None], "exact", closure=None, max_steps=50)
    assert result.outcome.step_rule == "trust"


def _box():
    return gq.load_surface(trimesh.creation.box((0.1, 0.06, 0.04)), fingertip_radius=0.01)


def test_two_contacts_on_one_facet_stall_then_escape():
    """A recorded degenerate start: u̇ = 0 exactly (f = 2n̂). Fixed: 300 steps of nothing; trust: stalled at once, or escaped."""
    surface = _box()
    top = 0.02 + 0.01
    start = np.array([[[0.01, 0.0, top], [-0.02, 0.01, top]]])
    plain = gq.refine_batch(surface, start, "exact", closure=None, max_steps=300, step_rule="fixed")[0]
    assert plain.status == "max_steps" and plain.force_error == pytest.approx(2.0)
    stalled = gq.refine_batch(surface, start, "exact", closure=None, max_steps=300, escapes=0)[0]
    assert stalled.status == "stalled" and stalled.steps <= 2
    escaped = gq.refine_batch(surface, start, "exact", max_steps=600)[0]
    assert escaped.outcome.escapes >= 1 and escaped.outcome.escape_steps[0] <= 2
    assert escaped.status == "converged" and escaped.force_error <= 1e-4
    assert escaped.closure.is_force_closure


def test_best_grasp_is_the_lowest_merit_visited():
    surface = gq.load_surface("mug", fingertip_radius=0.01)
    starts = surface.sample(8, rng=3).reshape(4, 2, 3)
    for result in gq.refine_batch(surface, starts, "approximate", max_steps=300):
        merit = np.max(result.history, axis=1)
        assert result.best.merit == pytest.approx(float(merit.min()), rel=1e-12)
        assert merit[result.best.step] == pytest.approx(result.best.merit)
        assert result.final.step == result.steps and result.final.merit == pytest.approx(float(merit[-1]))
        # closure is the best grasp's verdict
        assert result.closure is result.best.closure
        if result.converged:
            assert result.best.step == result.steps


def test_best_merit_never_rises_and_every_end_is_a_known_status():
    """On a scan the best grasp's merit (the running minimum of Φ) is monotone, free contacts
    accept every trial, and each trial ends with one of the documented statuses."""
    surface = gq.load_surface("mustard_bottle", fingertip_radius=0.01)
    starts = surface.sample(8, rng=1).reshape(4, 2, 3)
    for result in gq.refine_batch(surface, starts, "exact", closure=None, max_steps=400, escapes=0):
        merit = np.max(result.history, axis=1)
        best_so_far = np.minimum.accumulate(merit)
        assert np.all(np.diff(best_so_far) <= 0.0)
        assert result.best.merit == pytest.approx(float(best_so_far[-1]))
        assert result.outcome.accepted_steps == result.steps
        assert result.status in ("converged", "stalled", "max_steps", "oscillating", "diverging")
