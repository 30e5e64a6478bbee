"""A two-finger gripper refines a grasp of the towel roll, every step a QP that keeps the
palm and fingers clear of the roll and the table (the fix for the paper's Experiment 2).

Run: python examples/gripper_towel_roll.py
"""

import numpy as np

import graspqp as gq

gripper = gq.TwoFingerGripper()
roll = gq.load_surface("towel_roll", fingertip_radius=gripper.fingertip_radius)
limits = gq.default_limits(gripper, roll, table_height=0.0)

# One fingertip near the top rim, one on the side: the start the paper's palm hit the roll from.
start = gripper.from_contacts([0.0625, 0.0, 0.19], [-0.03, 0.05, 0.08], approach=(0.0, 0.0, -1.0))
result = gq.refine(roll, start, "approximate", hand=gripper, limits=limits, solver="daqp")

line = result.points[0] - result.points[1]
angle = np.degrees(np.arccos(abs(line[2]) / np.linalg.norm(line)))
records = result.step_records                    # per step: binding limits, slack, solver statistics
collision_steps = sum(any(label.startswith("collision") for label in step) for step in records.binding)
print(f"status {result.status} after {result.steps} steps; fingertip line at {angle:.1f} deg from the roll's axis")
print(f"collision limits binding on {collision_steps} of {result.steps} steps; force closure: "
      f"{result.closure.is_force_closure}")
