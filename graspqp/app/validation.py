"""Physics validation of a run's trials: the one code path of ``mesh-grasp validate`` and ``refine --validate``.

Both hand over refine trial records (``trials[]`` of a refine report: read back from JSON by
``validate``, just built by ``refine``), so a report validated later gets exactly the
verdicts ``refine --validate`` would have written. Per trial, the final grasp (fingertip
centres, contacts, normals; with a hand, its palm and links at ``final_configuration``)
goes to :func:`graspqp.physics.validate_batch`, and each
:class:`~graspqp.physics.ValidationResult` becomes the report's validation record
(:data:`graspqp.app.schema_validate.VALIDATION_RECORD`). The hold rates compare the physical
verdict with the refinement's: hold rate = held / validated, among all validated trials,
among the converged ones and among the force-closure ones.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, replace
from typing import Any, Sequence, TextIO

from .exits import EXIT_INPUT, CommandError
from .loading import reported_warnings
from .progress import Progress

__all__ = [
    "check_physics_available",
    "ValidationOptions",
    "validation_options",
    "validate_trials",
    "validation_record",
    "validation_summary",
]


def check_physics_available() -> None:
    """Raise :class:`~graspqp.physics.PhysicsNotAvailable` now, before any work, if MuJoCo is missing.

    (coacd is needed only for a non-convex mesh; its absence is found when one is decomposed.)
    """
    from ..physics.deps import import_mujoco

    import_mujoco()


@dataclass(frozen=True)
class ValidationOptions:
    """What ``--preset``, ``--mass`` and the noise options ask for.

    Attributes:
        preset: a name of :data:`graspqp.physics.PRESETS`.
        mass: the object's mass in kg (None: the preset's).
        noise: a :class:`graspqp.physics.PoseNoise`, or None for no replays.
    """

    preset: str = "graspqp"
    mass: float | None = None
    noise: Any = None

    def protocol(self) -> Any:
        """The :class:`graspqp.physics.ProtocolSettings` to run."""
        from ..physics import get_preset

        settings = get_preset(self.preset)
        return settings if self.mass is None else replace(settings, mass=self.mass)


def validation_options(args: argparse.Namespace) -> ValidationOptions:
    """The options of ``args`` (``refine --validate`` has no noise options: no replays)."""
    from ..physics import PoseNoise

    noise = None
    samples = getattr(args, "noise_samples", None)
    if samples:
        noise = PoseNoise(samples=samples, translation=args.noise_mm / 1000.0, rotation=args.noise_deg, seed=args.seed)
    return ValidationOptions(args.preset, args.mass, noise)


def _grasps(obj: Any, surface: Any, hand: Any, trials: Sequence[dict[str, Any]]) -> list[Any]:
    """The PhysicsGrasp of each trial's final grasp (with a hand, posed at its final configuration)."""
    from ..errors import InvalidInputError
    from ..physics import grasp_from_arrays

    grasps = []
    for trial in trials:
        final, configuration = trial["final"], trial.get("final_configuration")
        if hand is not None and configuration is None:
            raise CommandError(
                f"trial {trial['index']} has no final_configuration, which a {hand.describe()} needs to pose its palm "
                "and links (a report written before mesh-grasp recorded it): run mesh-grasp refine again", EXIT_INPUT)
        try:
            grasps.append(grasp_from_arrays(final["points"], final["contacts"], final["normals"], surface, hand=hand,
                                            configuration=configuration, length=obj.characteristic_length))
        except InvalidInputError as error:
            raise CommandError(f"trial {trial['index']}: its final grasp cannot be simulated: {error}", EXIT_INPUT) from None
    return grasps


def validation_record(result: Any, grasp: Any) -> dict[str, Any]:
    """One trial's report record from its :class:`~graspqp.physics.ValidationResult` and simulated grasp."""
    data = result.to_dict()
    robustness = data["robustness"]
    if robustness is not None:
        robustness = {key: robustness[key] for key in ("success_probability", "successes", "translations", "rotations")}
    return {
        "status": result.status,
        "success": bool(result.success),
        "failed": list(result.failed),
        "max_position_drift": result.max_position_drift,
        "max_rotation_drift": result.max_rotation_drift,
        "settle": data["settle"],
        "disturbances": data["disturbances"],
        "contact_distances": data["contact_distances"],
        "fingertip_radius": float(grasp.fingertip_radius),
        "hand_bodies": len(grasp.bodies),
        "grip_force": result.grip_force,
        "collision": result.collision,
        "collision_parts": result.collision_parts,
        "success_probability": None if robustness is None else robustness["success_probability"],
        "robustness": robustness,
        "time": result.timings.total,
    }


def _rate(held: int, count: int) -> float | None:
    return held / count if count else None


def validation_summary(trials: Sequence[dict[str, Any]], records: Sequence[dict[str, Any]], wall_time: float) -> dict[str, Any]:
    """Hold rates (held / count) over all validated trials, the converged ones and the force-closure ones."""
    pairs = list(zip(trials, records))
    converged = [record["success"] for trial, record in pairs if trial["converged"]]
    closed = [record["success"] for trial, record in pairs if trial["final"]["closure"]["is_force_closure"]]
    held = [record["success"] for record in records]
    probabilities = [record["success_probability"] for record in records if record["success_probability"] is not None]
    return {
        "validated": len(held),
        "held": sum(held),
        "hold_rate": _rate(sum(held), len(held)),
        "converged": len(converged),
        "held_converged": sum(converged),
        "hold_rate_converged": _rate(sum(converged), len(converged)),
        "force_closure": len(closed),
        "held_force_closure": sum(closed),
        "hold_rate_force_closure": _rate(sum(closed), len(closed)),
        "mean_success_probability": sum(probabilities) / len(probabilities) if probabilities else None,
        "wall_time": wall_time,
    }


def _settings_record(protocol: Any, noise: Any, trials: Sequence[dict[str, Any]]) -> dict[str, Any]:
    from ..physics import PROTOCOL_VERSION

    return {
        "preset": protocol.name,
        "protocol_version": PROTOCOL_VERSION,
        "mass": protocol.mass,
        "mu": protocol.mu,
        "disturbances": list(protocol.disturbances),
        "noise": None if noise is None else {"samples": noise.samples, "translation": noise.translation,
                                             "rotation": noise.rotation, "seed": noise.seed},
        "trials": [int(trial["index"]) for trial in trials],
    }


def validate_trials(
    surface: Any, hand: Any, trials: Sequence[dict[str, Any]], options: ValidationOptions, err: TextIO, progress: bool,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Validate each trial's final grasp: (one record per trial, the report's ``validation`` section).

    Args:
        surface: the surface the trials were refined on (its ρ is the fingertips').
        hand: the hand they were refined with (None: free contacts).
        trials: refine trial records (``index``, ``converged``, ``final``, ``final_configuration``).
        options: the protocol preset, mass and pose noise.
        err: where warnings and the progress bar go.
        progress: draw the progress bar (on a terminal, without --quiet).

    Raises:
        PhysicsNotAvailable: MuJoCo or coacd is missing (the command line: exit 2, naming the extra).
        CommandError: a trial's grasp cannot be simulated (EXIT_INPUT).
    """
    from ..physics import as_object, validate_batch

    began = time.perf_counter()
    protocol = options.protocol()
    obj = as_object(surface)
    grasps = _grasps(obj, surface, hand, trials)
    bar = Progress(len(grasps), err, progress, label="validated")
    # The warnings (a contact far from the collision surface) are printed once the bar is erased.
    with reported_warnings(err, []):
        try:
            results = validate_batch(grasps, obj, protocol, noise=options.noise,
                                     progress=lambda done, total: bar.advance(1))
        finally:
            bar.close()
    records = [validation_record(result, grasp) for result, grasp in zip(results, grasps)]
    section = {"settings": _settings_record(protocol, options.noise, trials),
               "summary": validation_summary(trials, records, time.perf_counter() - began)}
    return records, section
