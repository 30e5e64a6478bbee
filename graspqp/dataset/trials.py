"""The adapter: the ONE module of graspqp.dataset that calls the rest of graspqp.

Everything the dataset needs from the rest of the package (beyond the exceptions, the
input checks and ``__version__``) goes through the functions here, so that a change of
graspqp's public face is re-pointed in one place:

- :func:`load_object` — ``graspqp.load_mesh`` (then the manifest's scale) and
  ``graspqp.load_surface`` (repair, offset by the fingertip radius); a mesh that cannot be
  used raises a :class:`~graspqp.errors.GraspQPError` whose message is the recorded reason.
- :func:`run_trials` — per trial the seeded start (free contacts:
  ``surface.sample(k, rng=numpy.random.default_rng(seed))``; a hand, as ``mesh-grasp
  refine --hand HAND``: ``graspqp.refinement.model_starts.hand_starts(surface, hand, 1,
  seed, table_height=z)``, collision-free above the table at z, by default the object's lowest
  point ``object_base_height(surface)``, none with ``no_table``), then one
  ``graspqp.refine_batch(surface, starts, law, hand=, limits=, solver=, closure=)`` per
  chunk (the hand of :func:`hand_of`, its limits
  ``graspqp.default_limits(hand, surface, table_height=z)``: no body below the table),
  which scores every final grasp (``.closure``, ``.quality``); returns one row dict per trial
  (columns: :mod:`.schema`).
- :func:`hand_of` — the hand of the settings, built once per process: ``graspqp.TwoFingerGripper``,
  ``graspqp.hands.barrett.barrett_hand(contacts)`` or ``graspqp.hands.model.ModelHand`` (MuJoCo);
  :func:`check_hand_available` builds it in the driver first.
- :func:`bundled_mesh_paths` — ``graspqp.bundled_meshes`` (names accepted as inputs).
- :func:`atomic_outputs`, :func:`write_text_atomically` — the report writer's
  ``AtomicOutputs`` and ``atomic_write`` (temporary file beside the target, then
  ``os.replace``), used for the partitions and the manifest.

- :func:`validation_fields` — with ``settings.validate``, ``graspqp.physics.validate_batch``
  on a chunk's refined results (the hand's palm and links at their final configurations;
  the preset ``settings.preset``, its mass replaced by ``spec.mass`` when given; in this
  process, the engine already spreads the work) fills the ``validation_*`` columns; null
  otherwise. :func:`check_validation_available` raises ``PhysicsNotAvailable`` up front.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import GraspQPError, GraspQPWarning
from .inputs import ObjectSpec
from .seeds import trial_seed
from .settings import DatasetSettings


def bundled_mesh_paths() -> dict[str, Path]:
    """Name -> path of the bundled meshes (``graspqp.bundled_meshes``)."""
    from ..geometry.meshes import bundled_meshes

    return bundled_meshes()


def atomic_outputs() -> Any:
    """A :class:`graspqp.atomic.AtomicOutputs`: ``reserve(path)`` a temporary beside it, ``commit()``."""
    from ..atomic import AtomicOutputs

    return AtomicOutputs()


def write_text_atomically(path: Path, text: str) -> None:
    """:func:`graspqp.atomic.atomic_write`: the file is the old one or the new one, never half."""
    from ..atomic import atomic_write

    atomic_write(path, text)


@dataclass
class LoadedObject:
    """A usable object: its surface, the warnings loading it gave, and the time it took."""

    surface: Any
    warnings: list[str] = field(default_factory=list)
    load_time: float = 0.0


def load_object(spec: ObjectSpec, settings: DatasetSettings) -> LoadedObject:
    """Load, scale, repair and offset the object of ``spec``.

    Raises:
        GraspQPError: MeshError (missing, unreadable, empty, unrepairable mesh) or
            InvalidInputError (bad spec, mesh with a zero fingertip radius).
    """
    from ..geometry.meshes import load_mesh
    from ..surfaces.load import load_surface

    began = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GraspQPWarning)
        if spec.kind == "spec":
            surface = load_surface(spec.source, settings.finger_radius)
        else:
            mesh = load_mesh(spec.source)
            if spec.scale != 1.0:
                mesh.apply_scale(spec.scale)
            surface = load_surface(mesh, settings.finger_radius)
    texts = list(dict.fromkeys(" ".join(str(w.message).split()) for w in caught if issubclass(w.category, GraspQPWarning)))
    return LoadedObject(surface, texts, time.perf_counter() - began)


#: The validation columns of a trial that was not validated.
NOT_VALIDATED = {"validation_status": None, "validation_success": None, "validation_drift_m": None,
                 "validation_rotation_deg": None}


def check_validation_available(settings: DatasetSettings) -> None:
    """With ``settings.validate``, raise ``graspqp.physics.PhysicsNotAvailable`` now if MuJoCo is missing."""
    if settings.validate:
        from ..physics.deps import import_mujoco

        import_mujoco()


def _validate(surface: Any, results: Sequence[Any], protocol: Any, hand: Any) -> list[dict[str, Any]]:
    """The columns of each result; a chunk MuJoCo refuses is validated grasp by grasp, a refused grasp is "error"."""
    from ..physics import PhysicsNotAvailable, validate_batch

    try:
        with warnings.catch_warnings():
            # Far-contact warnings concern the simulated shape, not a row: kept out of the workers' stderr.
            warnings.simplefilter("ignore", GraspQPWarning)
            verdicts = validate_batch(results, surface, protocol, hand=hand, workers=1)
    except PhysicsNotAvailable:
        raise
    except GraspQPError:
        if len(results) == 1:
            return [{**NOT_VALIDATED, "validation_status": "error"}]
        return [row for result in results for row in _validate(surface, [result], protocol, hand)]
    return [{"validation_status": verdict.status, "validation_success": bool(verdict.success),
             "validation_drift_m": float(verdict.max_position_drift),
             "validation_rotation_deg": float(verdict.max_rotation_drift)} for verdict in verdicts]


def validation_fields(surface: Any, results: Sequence[Any], spec: ObjectSpec, settings: DatasetSettings,
                      hand: Any) -> list[dict[str, Any]]:
    """The ``validation_*`` columns of a chunk's refined trials: null unless ``settings.validate``.

    Each result's final grasp is simulated under ``settings.preset`` (with ``spec.mass`` when
    the manifest gives it); the columns are its status, success, largest drift (m) and
    rotation (degrees) over the settle and every disturbance.
    """
    if not settings.validate or not results:
        return [dict(NOT_VALIDATED) for _ in results]
    from dataclasses import replace

    from ..physics import get_preset

    protocol = get_preset(settings.preset)
    if spec.mass is not None:
        protocol = replace(protocol, mass=spec.mass)
    return _validate(surface, results, protocol, hand)


def _grasp(surface: Any, points: np.ndarray, configuration: np.ndarray, errors: np.ndarray, when: str) -> dict[str, Any]:
    query = surface.query(points)
    return {
        f"{when}_points": points.tolist(),
        f"{when}_contacts": query.contact.tolist(),
        f"{when}_normals": query.normal.tolist(),
        f"{when}_configuration": configuration.tolist(),
        f"{when}_force_error": float(errors[0]),
        f"{when}_moment_error": float(errors[1]),
    }


def _result_fields(surface: Any, result: Any, validation: dict[str, Any]) -> dict[str, Any]:
    """The columns a refined trial fills: status, grasps, residuals, closure, ε, validation."""
    configuration = result.configuration
    closure, quality = result.closure, result.quality
    return {
        "status": result.status,
        "converged": bool(result.converged),
        "message": None,
        "steps": int(result.steps),
        "escapes": int(result.outcome.escapes),
        **_grasp(surface, result.trajectory[0], configuration[0], result.history[0], "initial"),
        **_grasp(surface, result.points, configuration[-1], result.history[-1], "final"),
        # The final contacts and normals are the result's own (a hand's may differ from a re-query).
        "final_contacts": result.contacts.tolist(),
        "final_normals": result.normals.tolist(),
        "final_force": np.asarray(result.force).tolist(),
        "final_moment": np.asarray(result.moment).tolist(),
        "force_closure": bool(closure.is_force_closure),
        "closure_margin": float(closure.margin),
        "closure_rank": int(closure.rank),
        "closure_status": closure.status,
        "epsilon": float(quality.epsilon),
        "quality_status": quality.status,
        **validation,
    }


def _failed_fields(status: str, message: str) -> dict[str, Any]:
    """The columns of a trial that has no refinement result (no start found, or an error)."""
    from .schema import COLUMNS

    fields = {column.name: None for column in COLUMNS if column.nullable}
    return {**fields, "status": status, "converged": False, "message": " ".join(message.split())}


def table_height_of(surface: Any, settings: DatasetSettings) -> float | None:
    """z of the hand's table (m): ``settings.table_height``, else the object's lowest point; None without one."""
    if settings.table == "none":
        return None
    if settings.table_height is not None:
        return settings.table_height
    from ..refinement.starts import object_base_height

    return float(object_base_height(surface))


def _starts(surface: Any, hand: Any, seeds: Sequence[int], contacts: int, table_height: float | None) -> list[Any]:
    """Per seed the start (free: (k, 3) points; a hand: its (n,) collision-free configuration
    above the table at ``table_height``, by ``graspqp.refinement.model_starts.hand_starts`` as
    ``mesh-grasp refine``), or the reason there is none."""
    if hand is None:
        return [surface.sample(contacts, rng=np.random.default_rng(seed)) for seed in seeds]
    from ..refinement.model_starts import hand_starts

    starts: list[Any] = []
    for seed in seeds:
        try:
            starts.append(hand_starts(surface, hand, 1, seed, table_height=table_height)[0])
        except GraspQPError as error:
            starts.append(str(error))
    return starts


#: The hand of this process's settings: built once per process (a MuJoCo model is built from
#: the settings in each worker, never pickled).
_hands: dict[tuple[Any, ...], Any] = {}


def hand_of(settings: DatasetSettings) -> Any:
    """The hand of ``settings`` (None for free contacts), built once per process.

    Raises:
        HandsNotAvailable: a Barrett or model hand without MuJoCo (``pip install graspqp[hands]``).
        HandModelError: the model does not load, a fingertip is unknown, the file changed.
        InvalidInputError: ``finger_radius`` is not the hand's fingertip radius.
    """
    if settings.hand == "free":
        return None
    key = (settings.hand, settings.contacts, settings.fingertips, settings.fingertip_radius, settings.hand_sha256,
           settings.finger_radius)
    if key not in _hands:
        _hands.clear()
        _hands[key] = _build_hand(settings)
    return _hands[key]


def _build_hand(settings: DatasetSettings) -> Any:
    from ..hands import TwoFingerGripper

    if settings.hand == "gripper":
        return TwoFingerGripper(fingertip_radius=settings.finger_radius)
    if settings.hand == "barrett":
        from ..hands.barrett import barrett_hand

        hand = barrett_hand(settings.contacts)
    else:
        from ..errors import HandModelError
        from ..hands.model import ModelHand
        from .settings import model_sha256

        if model_sha256(settings.hand) != settings.hand_sha256:
            raise HandModelError(settings.hand, f"the file changed since the run started (SHA-256 {settings.hand_sha256})")
        members = [names if isinstance(names, str) else tuple(names) for names in settings.fingertips or ()]
        hand = ModelHand(settings.hand, members, settings.fingertip_radius,
                         aperture_range="closing" if settings.contacts == 2 else None)
    if not np.isclose(hand.fingertip_radius, settings.finger_radius, rtol=1e-12, atol=0.0):
        from ..errors import InvalidInputError

        raise InvalidInputError(f"finger_radius {settings.finger_radius:g} is not the fingertip radius "
                                f"{hand.fingertip_radius:g} of hand {settings.hand!r}: give finger_radius="
                                f"{hand.fingertip_radius!r} (the object's offset surface is the hand's)", "finger_radius")
    return hand


def check_hand_available(settings: DatasetSettings) -> None:
    """Build the hand of ``settings`` now, in the driver, so that a missing MuJoCo, a bad model
    or a wrong ``finger_radius`` raises before any work (:func:`hand_of`)."""
    hand_of(settings)


def _refine(surface: Any, hand: Any, starts: list[np.ndarray], settings: DatasetSettings,
            table_height: float | None, seeds: list[int]) -> list[Any]:
    """graspqp.refine_batch over ``starts`` (the gripper with restarts: one
    refine_hand_with_restarts per trial, seeded by its own seed, so no row depends on its
    chunk); a GraspQPError is returned in place of the results."""
    from ..closure.settings import ClosureSettings
    from ..limits import default_limits
    from ..refinement import refine_batch, refine_hand_with_restarts

    options: dict[str, Any] = {}
    if hand is not None:
        options = {"hand": hand, "limits": default_limits(hand, surface, table_height=table_height),
                   "solver": settings.solver}
    closure = ClosureSettings(mu=settings.mu, contact=settings.contact, edges=settings.edges)
    run = dict(max_steps=settings.max_steps, tol=settings.tol, closure=closure, **options)
    try:
        if settings.hand == "gripper" and settings.restarts:  # the restarts are the gripper's setting
            return [refine_hand_with_restarts(surface, start[None], settings.law, table_height=table_height,
                                              restarts=settings.restarts, seed=seed, **run)[0]
                    for start, seed in zip(starts, seeds)]
        return refine_batch(surface, np.stack(starts), settings.law, restarts=0, **run)
    except GraspQPError as error:
        if len(starts) == 1:
            return [error]
        # Which trial failed? Refine one by one (deterministic: the same chunk fails the same way).
        return [outcome for start, seed in zip(starts, seeds)
                for outcome in _refine(surface, hand, [start], settings, table_height, [seed])]


def run_trials(loaded: LoadedObject, spec: ObjectSpec, content_hash: str | None, settings: DatasetSettings,
               trials: Sequence[int]) -> list[dict[str, Any]]:
    """One row dict per trial in ``trials`` (refined together, as one chunk)."""
    began = time.perf_counter()
    surface = loaded.surface
    with warnings.catch_warnings():
        # What the model cannot represent was reported once, by the driver (check_hand_available).
        warnings.simplefilter("ignore", GraspQPWarning)
        hand = hand_of(settings)
    seeds = [trial_seed(settings.seed, spec.id, trial) for trial in trials]
    table_height = table_height_of(surface, settings)
    starts = _starts(surface, hand, seeds, settings.contacts, table_height)
    ready = [index for index, start in enumerate(starts) if not isinstance(start, str)]
    outcomes: list[Any] = list(starts)
    if ready:
        for index, outcome in zip(ready, _refine(surface, hand, [starts[i] for i in ready], settings, table_height,
                                                 [seeds[i] for i in ready])):
            outcomes[index] = outcome
    refined = [index for index, outcome in enumerate(outcomes) if not isinstance(outcome, (str, GraspQPError))]
    validations = dict(zip(refined, validation_fields(surface, [outcomes[i] for i in refined], spec, settings, hand)))
    share = (time.perf_counter() - began) / len(trials)
    rows = []
    for index, (trial, seed, outcome) in enumerate(zip(trials, seeds, outcomes)):
        if isinstance(outcome, str):
            fields = _failed_fields("no_start", outcome)
        elif isinstance(outcome, GraspQPError):
            fields = _failed_fields("error", f"{type(outcome).__name__}: {outcome}")
        else:
            fields = _result_fields(surface, outcome, validations[index])
        # The object's columns last: a failed trial's fields null every nullable column.
        rows.append({
            **fields, "object_id": spec.id, "mesh_sha256": content_hash, "source": spec.source, "scale": spec.scale,
            "mass": spec.mass, "hand": settings.hand, "law": settings.law, "table_height": table_height,
            "trial": int(trial), "seed": seed, "time_load_s": loaded.load_time, "time_trial_s": share,
        })
    return rows
