"""run_refinement and its settings: the loop any stepper runs in."""

from __future__ import annotations

import pytest

import graspqp as gq
from graspqp.hands import TwoFingerGripper
from graspqp.limits import default_limits
from graspqp.optim import QPProblem
from graspqp.refinement import LoopSettings, QPStepper, run_refinement
from graspqp.solvers import available_solvers


def test_stepper_details_and_problems_are_recorded(roll, roll_starts):
    gripper = TwoFingerGripper()
    limits = default_limits(gripper, roll, table_height=0.0)
    stepper = QPStepper(gripper, limits, record_problems=True)
    state = stepper.initial_state(roll_starts(gripper)[1])
    settings = LoopSettings(step=0.05, max_move=0.05, tol=1e-4, max_steps=40)
    result = run_refinement(roll, stepper, state, gq.get_law("approximate"), settings,
                            length_scale=roll.characteristic_length)[0]
    records = result.step_records
    assert len(records.binding) == len(records.problems) == result.steps
    assert len(records.solve_time) == result.steps and all(t > 0 for t in records.solve_time)
    assert set(records.backend) <= set(available_solvers())
    assert all(isinstance(p, QPProblem) for p in records.problems)


@pytest.mark.parametrize(
    "kwargs, argument",
    [({"step": 0.0}, "step"), ({"max_move": -1.0}, "max_move"), ({"tol": 0.0}, "tol"),
     ({"max_steps": 2.5}, "max_steps"), ({"max_steps": -1}, "max_steps")],
)
def test_loop_settings_are_validated(kwargs, argument):
    with pytest.raises(gq.InvalidInputError) as error:
        LoopSettings(**kwargs)
    assert error.value.argument == argument


def test_loop_settings_keep_max_steps_an_integer():
    assert LoopSettings(max_steps=10.0).max_steps == 10 and isinstance(LoopSettings(max_steps=10.0).max_steps, int)
    assert LoopSettings() == LoopSettings(0.05, 0.05, 1e-4, 2000)
