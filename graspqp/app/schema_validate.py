"""The physics-validation fields of the reports: one trial's verdict, the run's settings and totals.

The same nodes describe ``mesh-grasp validate REPORT.json`` (its report, :data:`VALIDATE_FIELDS`)
and ``mesh-grasp refine --validate`` (the optional ``trials[].validation`` and ``validation``
of a refine report), because one code path (:mod:`graspqp.app.validation`) writes both.
The records are :class:`graspqp.physics.ValidationResult` (``to_dict()``) reshaped for a report.
"""

from __future__ import annotations

from typing import Any

from .schema_nodes import array_node as _array
from .schema_nodes import boolean_node as _boolean
from .schema_nodes import integer_node as _integer
from .schema_nodes import number_node as _number
from .schema_nodes import object_node as _object
from .schema_nodes import string_node as _string
from .schema_nodes import vector3_node as _vector3

__all__ = ["VALIDATION_RECORD", "VALIDATION_SECTION", "SOURCE_REPORT", "VALIDATED_TRIAL", "VALIDATE_DESCRIPTION"]

_REASONS = "\"\" when it held, else drift, rotation, lost_contact, penetration or unstable."


def _flags(description: str) -> dict[str, Any]:
    return _array(description, {"type": "boolean", "description": "touching"})


def _numbers(description: str, item: str) -> dict[str, Any]:
    return _array(description, {"type": "number", "description": item})


_SETTLE = _object(
    "The squeeze and settle phase (gravity off).",
    {
        "stable": _boolean("The object stayed within the drift limits and every fingertip touches it."),
        "reason": _string("Why it failed: " + _REASONS),
        "position_drift": _number("Largest centre-of-mass displacement from the start, metres.", minimum=0),
        "rotation_drift": _number("Largest rotation from the start, degrees.", minimum=0),
        "touching": _flags("Per fingertip, whether it touches the object at the end."),
        "normal_forces": _numbers("Per fingertip, its total normal force at the end, newtons.", "force"),
        "penetration": _number("Deepest start penetration of a hand body into the object, metres (0: none).", minimum=0),
        "penetrating_body": _string("That body's geom (\"\" when none)."),
    },
)

_DISTURBANCE = _object(
    "One disturbance, applied from the settled state.",
    {
        "name": _string("+fx, -fx, ... (a force along an axis) or +tx, ... (a torque about it)."),
        "force": _vector3("Applied force, newtons, world axes, at the centre of mass."),
        "torque": _vector3("Applied torque, newton metres."),
        "held": _boolean("Drift stayed under the limits and every fingertip still touches."),
        "reason": _string("Why it failed: " + _REASONS),
        "position_drift": _number("Largest centre-of-mass displacement from the settled pose, metres.", minimum=0),
        "rotation_drift": _number("Largest rotation from the settled pose, degrees.", minimum=0),
        "touching": _flags("Per fingertip, whether it touches at the end."),
        "duration": _number("Simulated seconds (shorter than ramp + hold when it stopped early).", minimum=0),
    },
)

_ROBUSTNESS = _object(
    "Replays under pose noise (null without --noise-samples).",
    {
        "success_probability": _number("Fraction of the replays that succeeded.", minimum=0),
        "successes": _flags("Each replay's verdict."),
        "translations": _array("Each replay's hand translation, metres.", _vector3("translation")),
        "rotations": _array("Each replay's hand rotation vector, radians.", _vector3("rotation vector")),
    },
    nullable=True,
)

VALIDATION_RECORD = _object(
    "The physical verdict on the trial's final grasp (graspqp.physics.validate; docs/physics.md).",
    {
        "status": _string(
            "held, or the first failure: penetration (a hand body starts inside the object), settle (the squeeze "
            "did not settle), slipped (a disturbance was not held).",
            enum=["held", "slipped", "settle", "penetration"],
        ),
        "success": _boolean("The squeeze settled and every disturbance was held."),
        "failed": _array("Names of the disturbances not held.", {"type": "string", "description": "disturbance"}),
        "max_position_drift": _number("Largest drift over the settle and every disturbance, metres.", minimum=0),
        "max_rotation_drift": _number("Largest rotation over the settle and every disturbance, degrees.", minimum=0),
        "settle": _SETTLE,
        "disturbances": _array("One per disturbance, in the protocol's order (empty when the settle failed).", _DISTURBANCE),
        "contact_distances": _numbers(
            "Per contact, its distance from the collision surface, metres (0 for a primitive).", "distance"),
        "fingertip_radius": _number("rho simulated, metres (0.05 L for a grasp refined with point contacts).", minimum=0),
        "hand_bodies": _integer("Palm and links simulated as collision bodies (0 for free contacts).", minimum=0),
        "grip_force": _number("Each fingertip's nominal push, newtons.", minimum=0),
        "collision": _string("How the object collided: primitive, convex, hull or coacd."),
        "collision_parts": _integer("Its convex part count.", minimum=1),
        "success_probability": _number("The replays' success fraction (null without pose noise).", nullable=True, minimum=0),
        "robustness": _ROBUSTNESS,
        "time": _number("Wall-clock seconds of this validation (the first also pays the decomposition).", minimum=0),
    },
)

_NOISE = _object(
    "Pose-noise replays per grasp (graspqp.physics.PoseNoise; null without --noise-samples).",
    {
        "samples": _integer("Replays per grasp.", minimum=1),
        "translation": _number("Each coordinate of the hand's translation uniform in [-a, a], metres.", minimum=0),
        "rotation": _number("Rotation angle uniform in [-b, b] about a random axis, degrees.", minimum=0),
        "seed": _integer("Seed of the noise generator.", minimum=0),
    },
    nullable=True,
)


def _rate(noun: str) -> dict[str, Any]:
    return _number(f"held / {noun} (null when there are none).", nullable=True, minimum=0)


_VALIDATION_SETTINGS = _object(
    "How the grasps were validated.",
    {
        "preset": _string("The protocol preset (graspqp.physics.PRESETS).", enum=["graspqp", "dexgraspbench"]),
        "protocol_version": _integer("graspqp.physics.PROTOCOL_VERSION of the protocol.", minimum=1),
        "mass": _number("The object's mass m, kilograms (forces are multiples of m g).", minimum=0),
        "mu": _number("Coulomb friction at every fingertip in the simulation.", minimum=0),
        "disturbances": _array("The disturbances applied, in order.", {"type": "string", "description": "name"}),
        "noise": _NOISE,
        "trials": _array("The trial indices validated, in order.", {"type": "integer", "description": "trial"}),
    },
)

_VALIDATION_SUMMARY = _object(
    "Hold rates over the validated trials.",
    {
        "validated": _integer("Trials validated.", minimum=0),
        "held": _integer("Of those, grasps that held.", minimum=0),
        "hold_rate": _rate("validated"),
        "converged": _integer("Validated trials that converged.", minimum=0),
        "held_converged": _integer("Of those, grasps that held.", minimum=0),
        "hold_rate_converged": _rate("converged"),
        "force_closure": _integer("Validated trials whose final grasp is force closure.", minimum=0),
        "held_force_closure": _integer("Of those, grasps that held.", minimum=0),
        "hold_rate_force_closure": _rate("force closure"),
        "mean_success_probability": _number("Mean success probability under pose noise (null without it).",
                                            nullable=True, minimum=0),
        "wall_time": _number("Seconds spent validating (decomposition included).", minimum=0),
    },
)

VALIDATION_SECTION = _object(
    "The physics validation of the run: its settings and hold rates.",
    {"settings": _VALIDATION_SETTINGS, "summary": _VALIDATION_SUMMARY},
)

SOURCE_REPORT = _object(
    "The refine report that was validated.",
    {
        "path": _string("The file read, as given."),
        "created": _string("When that report was written (its own created)."),
        "argv": _array("Its command-line arguments.", {"type": "string", "description": "argument"}),
        "version": _string("The graspqp version that wrote it."),
    },
)

VALIDATED_TRIAL = _object(
    "One validated trial: the refine verdicts it is compared with, and its physical verdict.",
    {
        "index": _integer("The trial's index in the refine report.", minimum=0),
        "converged": _boolean("The refinement converged (from the refine report)."),
        "status": _string("How the refinement ended (from the refine report)."),
        "force_closure": _boolean("The final grasp is force closure (from the refine report)."),
        "epsilon": _number("Its Ferrari-Canny epsilon (from the refine report).", minimum=0),
        "validation": VALIDATION_RECORD,
    },
)

VALIDATE_DESCRIPTION = (
    "mesh-grasp validate REPORT.json --out NEW.json: every trial's final grasp of a refine report simulated in MuJoCo "
    "(graspqp.physics; docs/physics.md) under a documented protocol: does it hold when pushed?"
)
