"""RefineResult and its typed per-step records: documented types, one entry per step taken."""

from __future__ import annotations

import numpy as np

import graspqp as gq
from graspqp.hands import TwoFingerGripper
from graspqp.optim import QPProblem
from graspqp.refinement import RefineResult, StepRecords


def _check_records(result: RefineResult, records: StepRecords, contacts: int) -> None:
    steps = result.steps
    assert isinstance(records.hand, str) and records.hand
    assert isinstance(records.limits, tuple) and all(isinstance(limit, str) for limit in records.limits)
    assert isinstance(records.solver_chain, tuple) and all(isinstance(name, str) for name in records.solver_chain)
    assert records.stepper_status in ("running", "solver_failed")
    assert records.stopped_at is None and records.message == ""
    # Per step: one entry for each step taken, of the documented type.
    assert isinstance(records.binding, tuple) and len(records.binding) == steps
    assert all(isinstance(labels, tuple) and all(isinstance(label, str) for label in labels)
               for labels in records.binding)
    assert isinstance(records.slack, tuple) and len(records.slack) == steps
    assert all(isinstance(relaxed, dict) and all(isinstance(v, float) for v in relaxed.values())
               for relaxed in records.slack)
    assert isinstance(records.backend, tuple) and len(records.backend) == steps
    assert all(name in records.solver_chain for name in records.backend)
    assert records.fell_back.dtype == np.bool_ and records.fell_back.shape == (steps,)
    for times in (records.build_time, records.solve_time, records.check_time):
        assert times.dtype == np.float64 and times.shape == (steps,) and np.all(times >= 0)
    assert isinstance(records.problems, tuple) and len(records.problems) == steps
    assert all(isinstance(problem, QPProblem) and problem.n == 7 for problem in records.problems)
    # Run-level values.
    assert records.fingertip_distance.shape == (contacts,)
    assert np.all(np.abs(records.fingertip_distance) <= records.contact_tolerance) or not result.converged
    assert isinstance(records.contact_tolerance, float)
    assert records.solves == steps and isinstance(records.fallbacks, int)
    assert isinstance(records.slack_steps, int) and isinstance(records.max_slack, float)
    assert isinstance(records.relaxed_rows, tuple) and isinstance(records.binding_counts, dict)
    assert sum(records.binding_counts.values()) == sum(len(labels) for labels in records.binding)


def test_step_records_have_the_documented_types_and_one_entry_per_step(roll, roll_starts):
    gripper = TwoFingerGripper()
    # A batch whose grasps stop at different steps: each keeps only the steps it took.
    starts = np.stack(roll_starts(gripper))
    results = gq.refine_batch(roll, starts, "approximate", hand=gripper, max_steps=120, record_problems=True,
                              closure=None)
    assert len({result.steps for result in results}) > 1
    for result in results:
        assert isinstance(result.step_records, StepRecords)
        _check_records(result, result.step_records, gripper.contact_count)
        assert result.history.shape == (result.steps + 1, 2)
        assert result.configuration.shape == (result.steps + 1, gripper.dof)


def test_problems_are_recorded_only_on_request(roll, roll_starts):
    gripper = TwoFingerGripper()
    result = gq.refine(roll, roll_starts(gripper)[0], "approximate", hand=gripper, max_steps=5, closure=None)
    assert result.steps == 5 and result.step_records.problems == ()
    assert len(result.step_records.binding) == 5


def test_free_contacts_have_no_step_records():
    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    result = gq.refine(surface, surface.sample(2, rng=3), "exact", max_steps=10, closure=None)
    assert result.step_records is None
