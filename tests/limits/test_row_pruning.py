"""Collision rows that cannot bind (graspqp.limits.row_pruning): the pruned rows are the full
rows below the threshold, the rows left out cannot bind, and the step QP's answer is the same.

Recorded inputs: the gripper at 30 configurations of refined trajectories on the bundled mustard
bottle (``data/mustard_configurations.npz``) and the Barrett-like hand at the recorded cracker box
step 302 and 20 poses about it (as ``recorded_edge_rows``), where links touch and penetrate pieces.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspqp.bench.step_speed import OneGraspStep
from graspqp.hands import barrett_hand
from graspqp.limits import CollisionLimit, JointLimit, ObjectObstacle, StepLimit, TablePlane
from graspqp.limits.row_pruning import PRUNE_TOLERANCE, RowPruning, corner_jacobians
from graspqp.step import StepSettings, build_step_unchecked, solve_step
from graspqp.surfaces import Cylinder
from graspqp.surfaces.load import load_surface

from .recorded_edge_rows import CRACKER_STEP_302

WITHIN = 0.03
NEARS = (0.002, 0.004, 0.008, 0.015)
CONFIGURATIONS = np.load(Path(__file__).parent / "data" / "mustard_configurations.npz")["configurations"]


@pytest.fixture(scope="module")
def stepper(gripper, mustard, obstacle) -> OneGraspStep:
    step = StepLimit(length=0.2 * mustard.characteristic_length, angle=0.2)
    return OneGraspStep(mustard, gripper, [JointLimit(), step, CollisionLimit([obstacle, TablePlane(0.0)])])


def assert_pruned_rows_are_full_rows(full, pruned, near: float) -> int:
    """Per body: the pruned rows are full rows, bit for bit and in order; every full row left out
    is at least ``near`` − PRUNE_TOLERANCE away. Returns the number of rows left out."""
    dropped = 0
    for whole, part in zip(full, pruned):
        rows = {label: (d, w, n) for label, d, w, n in zip(whole.labels, whole.distance, whole.point, whole.normal)}
        assert [label for label in whole.labels if label in set(part.labels)] == list(part.labels)
        for label, d, w, n in zip(part.labels, part.distance, part.point, part.normal):
            assert d == rows[label][0]
            assert np.array_equal(w, rows[label][1]) and np.array_equal(n, rows[label][2])
        for label in set(rows) - set(part.labels):
            assert rows[label][0] >= near - PRUNE_TOLERANCE, label
            dropped += 1
    return dropped


def test_mesh_rows_below_the_threshold_are_the_full_rows(gripper, obstacle):
    dropped = 0
    for q in CONFIGURATIONS:
        bodies = gripper.bodies(q)
        full = obstacle.rows_of(bodies, WITHIN)
        for near in NEARS:
            pruned = obstacle.rows_of(bodies, WITHIN, [near] * len(bodies))
            dropped += assert_pruned_rows_are_full_rows(full, pruned, near)
        assert_pruned_rows_are_full_rows(full, obstacle.rows_of(bodies, WITHIN, [WITHIN] * len(bodies)), WITHIN)
    assert dropped > 500


def test_pruned_rows_without_numba_are_the_same(gripper, mustard, obstacle, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "numba", None)  # import numba raises ImportError
    plain = ObjectObstacle(mustard)
    assert not plain._planes.compiled
    for q in CONFIGURATIONS[::4]:
        bodies = gripper.bodies(q)
        for near in NEARS[:2]:
            first = obstacle.rows_of(bodies, WITHIN, [near] * len(bodies))
            second = plain.rows_of(bodies, WITHIN, [near] * len(bodies))
            for a, b in zip(first, second):
                assert a.labels == b.labels
                np.testing.assert_allclose(a.distance, b.distance, rtol=0, atol=1e-12)
                np.testing.assert_allclose(a.point, b.point, rtol=0, atol=1e-12)
                np.testing.assert_allclose(a.normal, b.normal, rtol=0, atol=1e-12)


def test_touching_and_primitive_rows_below_the_threshold_are_the_full_rows(gripper):
    """Barrett links touching and penetrating the cracker box's pieces; the gripper on a cylinder."""
    hand = barrett_hand(3)
    cracker = ObjectObstacle(load_surface("cracker_box", fingertip_radius=0.0125))
    rng = np.random.default_rng(302)
    touching, dropped = 0, 0
    for q in [CRACKER_STEP_302] + [CRACKER_STEP_302 + rng.normal(scale=0.01, size=10) for _ in range(20)]:
        bodies = [b for b in hand.bodies(q) if b.kind != "fingertip"]
        full = cracker.rows_of(bodies, WITHIN)
        touching += sum(int(np.any(rows.distance <= 0.0)) for rows in full)
        for near in NEARS:
            dropped += assert_pruned_rows_are_full_rows(full, cracker.rows_of(bodies, WITHIN, [near] * len(bodies)),
                                                        near)
    assert touching > 5 and dropped > 100
    roll = ObjectObstacle(Cylinder(0.05, 0.20, gripper.fingertip_radius, center=(0.0, 0.0, 0.10)))
    base = gripper.from_contacts((-0.0625, 0.0, 0.05), (0.0625, 0.0, 0.05), approach=(0.0, 0.0, -1.0))
    for q in [base] + [base + rng.normal(scale=0.01, size=7) for _ in range(20)]:
        bodies = gripper.bodies(q)
        full = roll.rows_of(bodies, WITHIN)
        for near in NEARS:
            assert_pruned_rows_are_full_rows(full, roll.rows_of(bodies, WITHIN, [near] * len(bodies)), near)


def test_the_pruned_step_is_the_full_step(stepper, gripper):
    """Same QP answer (bit for bit here; 1e-12 asked) and binding labels, pruned or not, and the
    check holds where no fallback was needed."""
    pruned_steps = 0
    for q in CONFIGURATIONS:
        sensed = stepper.sense(q)
        limits, settings, solver = stepper.stepper.limits, stepper.stepper.settings, stepper.stepper.solver
        full = solve_step(*build_step_unchecked(gripper, q, *sensed, limits, settings), solver)
        problem, metadata = build_step_unchecked(gripper, q, *sensed, limits, settings, prune=True)
        pruned = solve_step(problem, metadata, solver)
        assert pruned.binding == full.binding
        np.testing.assert_allclose(pruned.dq, full.dq, rtol=0, atol=1e-12)
        assert pruned.slack.keys() == full.slack.keys()
        pruned_steps += bool(metadata.pruning)
    assert pruned_steps > 20


def test_rows_left_out_do_not_bind(stepper, gripper):
    """Every row the pruned build leaves out holds strictly at the full QP's answer, and the reach
    bound −n̂ᵀJ_w Δq ≤ max_c ‖J_c Δq‖ holds for it at random steps in the step box."""
    rng = np.random.default_rng(11)
    left_out = 0
    limits, settings, solver = stepper.stepper.limits, stepper.stepper.settings, stepper.stepper.solver
    for q in CONFIGURATIONS:
        sensed = stepper.sense(q)
        full_problem, full_metadata = build_step_unchecked(gripper, q, *sensed, limits, settings)
        full = solve_step(full_problem, full_metadata, solver)
        _, metadata = build_step_unchecked(gripper, q, *sensed, limits, settings, prune=True)
        kept = set(metadata.constraint.labels)
        rows = [i for i, label in enumerate(full_metadata.constraint.labels) if label not in kept]
        G, h = full_metadata.constraint.G[rows], full_metadata.constraint.h[rows]
        assert np.all(G @ full.dq < h)
        if not metadata.pruning:
            continue
        check = metadata.pruning[0]
        bodies = {body.name: body for body in gripper.bodies(q)}
        jacobians = corner_jacobians(gripper, q, [bodies[name] for name in check.names])
        box = full_metadata.box
        for _ in range(5):
            dq = rng.uniform(box.lower, box.upper)
            reach = dict(zip(check.names, RowPruning.reach_of(jacobians, dq)))
            for i in rows:
                body = full_metadata.constraint.labels[i].split(":", 1)[1].split("/", 1)[0]
                if body in reach:
                    assert full_metadata.constraint.G[i] @ dq <= reach[body] * (1 + 1e-12) + 1e-15
        left_out += len(rows)
    assert left_out > 300


def test_a_failed_check_solves_the_full_step(stepper, gripper, monkeypatch):
    q = CONFIGURATIONS[7]
    sensed = stepper.sense(q)
    limits, settings, solver = stepper.stepper.limits, stepper.stepper.settings, stepper.stepper.solver
    full = solve_step(*build_step_unchecked(gripper, q, *sensed, limits, settings), solver)
    problem, metadata = build_step_unchecked(gripper, q, *sensed, limits, settings, prune=True)
    assert metadata.pruning and metadata.rebuild is not None
    monkeypatch.setattr(RowPruning, "holds", lambda self, dq: False)
    outcome = solve_step(problem, metadata, solver)
    assert outcome.problem is not problem and outcome.problem.G.shape == full.problem.G.shape
    np.testing.assert_array_equal(outcome.dq, full.dq)
    assert outcome.binding == full.binding and outcome.build_time > 0.0


def test_no_pruning_with_the_escape_term(stepper, gripper):
    q = CONFIGURATIONS[7]
    sensed = stepper.sense(q)
    settings = StepSettings(escape_gain=0.5)
    _, metadata = build_step_unchecked(gripper, q, *sensed, stepper.stepper.limits, settings, prune=True)
    _, full = build_step_unchecked(gripper, q, *sensed, stepper.stepper.limits, settings)
    assert metadata.pruning == () and metadata.constraint.labels == full.constraint.labels
