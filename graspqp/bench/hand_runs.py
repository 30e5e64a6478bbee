"""What a model hand's runs add to the gripper's summaries: joint limits, couplings, real fingertips.

For every run of :func:`~graspqp.bench.run_gripper_experiment` with a
:class:`~graspqp.hands.ModelHand` (the Barrett-like hand), along each whole trajectory:

* ``joint_limit_violation``: the largest amount by which any model joint — coupled ones
  included, each against its own range — left its range (m or rad; 0 means none);
* ``coupling_residual``: the largest |q_dep − (a + c q_driver)| over the coupled joints, from
  the joint values MuJoCo was posed with (0 by construction: couplings are reduced
  coordinates, recorded so that a regression would show);
* ``joint_binding``: per joint-limit row label, the trials in which it was binding at some
  step, and ``joint_binding_steps`` the steps;
* ``real_fingertip_gap``: for virtual fingers, each real fingertip's final distance from the
  surface (the law controls only their mean), median and extremes over the trials;
* ``restarted_trials``: trials re-placed at least once
  (:func:`~graspqp.refinement.refine_hand_with_restarts`; 0 for plain runs) and
  ``restarts_used`` the restarts over all trials.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import as_instance
from .arguments import as_results, as_surface

__all__ = ["hand_run_fields", "run_hand_experiment"]

Array = NDArray[np.float64]


def _joint_fields(hand: Any, configurations: Array) -> tuple[float, float]:
    """(largest range violation, largest coupling residual) along one trajectory."""
    description = hand.description
    joints = description.joints
    theta = configurations[:, 6:]
    addresses = [joint.qpos for joint in joints]
    values = np.empty((theta.shape[0], len(joints)))
    for step, row in enumerate(theta):  # the joint values MuJoCo is posed with, read back from its qpos
        hand.kinematics.update(np.ascontiguousarray(row))
        values[step] = hand.kinematics.data.qpos[addresses]
    violation, residual = 0.0, 0.0
    names = list(description.coordinates)
    for column, joint in enumerate(joints):
        if joint.range is not None:
            low, high = joint.range
            violation = max(violation, float(np.max(np.maximum(low - values[:, column], values[:, column] - high))))
        if joint.driver and joint.driver != joint.name:
            driver = theta[:, names.index(joint.driver)]
            residual = max(residual, float(np.max(np.abs(values[:, column] - (joint.offset + joint.ratio * driver)))))
    return max(violation, 0.0), residual


def hand_run_fields(hand: Any, surface: Any, results: Sequence[Any]) -> dict[str, Any]:
    """The fields of the module docstring for one run.

    Raises:
        InvalidInputError: not a ModelHand and a Surface, results not a non-empty list of RefineResult with step records.
    """
    from ..hands import ModelHand

    as_instance(hand, ModelHand, "hand")
    as_surface(surface)
    results = as_results(results, recorded=True, reads=("configuration",))
    violation, residual = 0.0, 0.0
    trials: dict[str, int] = {}
    steps: dict[str, int] = {}
    gaps = []
    for result in results:
        v, r = _joint_fields(hand, result.configuration)
        violation, residual = max(violation, v), max(residual, r)
        seen: set[str] = set()
        for labels in result.step_records.binding:
            for label in labels:
                if label.startswith("joint:"):
                    steps[label] = steps.get(label, 0) + 1
                    seen.add(label)
        for label in seen:
            trials[label] = trials.get(label, 0) + 1
        gaps.append(surface.signed_distance(hand.real_fingertips(result.configuration[-1])))
    gap = np.array(gaps)
    # Restarts are outcome.escapes (refine_hand_with_restarts); a result without an outcome has none.
    restarts = [int(getattr(getattr(result, "outcome", None), "escapes", 0)) for result in results]
    return {
        "joint_limit_violation": violation,
        "coupling_residual": residual,
        "joint_binding": dict(sorted(trials.items())),
        "joint_binding_steps": dict(sorted(steps.items())),
        "real_fingertip_gap": {"median": np.median(gap, axis=0).tolist(), "min": gap.min(axis=0).tolist(),
                               "max": gap.max(axis=0).tolist()},
        "restarted_trials": sum(count > 0 for count in restarts),
        "restarts_used": sum(restarts),
    }


def run_hand_experiment(surface: Any, hand: Any, obstacle: Any, starts: Array, kinds: Sequence[str], max_steps: int,
                        near_half_pi: bool = True, progress: Any = None, restarts: int = 0,
                        seed: int = 0) -> dict[str, dict[str, Any]]:
    """:func:`~graspqp.bench.run_gripper_experiment` for a model hand, each run with :func:`hand_run_fields`
    (``restarts``, ``seed``: each trial with :func:`~graspqp.refinement.refine_hand_with_restarts`)."""
    from .gripper_runs import run_gripper_experiment

    summaries, _ = run_gripper_experiment(surface, hand, obstacle, starts, kinds, max_steps, near_half_pi=near_half_pi,
                                          progress=progress, extra=lambda results: hand_run_fields(hand, surface, results),
                                          restarts=restarts, seed=seed)
    return summaries
