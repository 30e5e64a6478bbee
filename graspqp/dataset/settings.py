"""What every trial of a dataset run is refined and judged with: one frozen bundle."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..ranges import LENGTH_MAX, MAX_BATCH, MAX_EDGES, MAX_RESTARTS, MAX_SEED, MAX_STEPS, MU_MAX, TOL_MAX, as_positive
from ..errors import HandModelError, InvalidInputError, UnknownNameError

#: The hands named by name: free-floating contacts, the two-finger gripper, the bundled
#: Barrett-like hand; any other ``hand`` is a model file with one of :data:`MODEL_SUFFIXES`.
HANDS = ("free", "gripper", "barrett")
MODEL_SUFFIXES = (".xml", ".mjcf", ".urdf")
#: The settings of a model-file hand: left out of :meth:`DatasetSettings.to_dict` while None,
#: so the fingerprints of free, gripper and barrett datasets are those of earlier versions.
MODEL_FIELDS = ("fingertips", "fingertip_radius", "hand_sha256")
#: The control laws (graspqp.LAWS) by name.
LAW_NAMES = ("exact", "approximate", "switching", "force", "moment")
CONTACT_MODELS = ("soft", "hard")
#: graspqp.physics.PRESETS by name (spelled out: the settings are read without importing graspqp.physics).
VALIDATION_PRESETS = ("graspqp", "dexgraspbench")
#: Bumped when the same settings start giving other rows (3: a held or stalled gripper trial
#: is restarted at reachable antipodal pairs, ``restarts``; 2: the gripper's starts are
#: collision-free above a table, ``clear_gripper_starts``, and the table is a limit; 1 drew
#: ``gripper_starts`` with no table). Part of the fingerprint, so ``--resume`` never mixes them.
SETTINGS_VERSION = 3


@dataclass(frozen=True)
class DatasetSettings:
    """Every setting that changes a row (the engine, worker count and task size do not).

    Attributes:
        hand: "free" (free-floating contacts), "gripper" (graspqp.TwoFingerGripper), "barrett"
            (graspqp.hands.barrett_hand(contacts)), or the path of an MJCF/URDF model
            (graspqp.hands.ModelHand, through MuJoCo: the hands extra).
        law: control law name (see graspqp.LAWS).
        contacts: contacts per grasp, 2 or 3 (the gripper has 2; a model hand one per fingertip).
        trials: random starts per object.
        seed: base seed; trial t of object o starts from
            ``numpy.random.default_rng(trial_seed(seed, o, t))`` (see :mod:`.seeds`).
        max_steps: iteration budget per trial.
        tol: converged when ‖f‖ ≤ tol and ‖m‖/L ≤ tol.
        finger_radius: fingertip radius ρ in metres (a mesh needs ρ > 0).
        mu, contact, edges: friction model of the force-closure verdict and ε.
        solver: QP backend of the gripper's step QP (None: the default).
        chunk: trials refined together in one batch (fixed, so that the rows do not depend
            on how the work is split between workers).
        validate: simulate every refined trial's final grasp in MuJoCo (graspqp.physics,
            the physics extra) and fill the ``validation_*`` columns; False leaves them null.
        preset: the validation protocol (a name of graspqp.physics.PRESETS); the object's
            manifest ``mass``, when given, replaces the preset's.
        table_height: gripper only: z (m, object frame) of the table the hand starts above and
            never goes below; None puts it at the object's lowest point (as ``mesh-grasp
            refine --table-height``).
        no_table: gripper only: no table (``--no-table``): starts from every side.
        restarts: gripper only: a trial held by a limit or stalled without progress is re-placed
            at a reachable antipodal pair at most this often within ``max_steps``
            (:func:`graspqp.refinement.refine_hand_with_restarts`, seeded by the trial's seed); 0: never.
        fingertips: model hands only: one entry per contact, a site, geom or body name, or a
            tuple of names grouped as one virtual finger (``--fingertips A+B,C``).
        fingertip_radius: model hands only: the fingertip radius R (m); None: the sphere sites'.
            ``finger_radius`` must be the hand's radius (the object's offset surface is the hand's).
        hand_sha256: model hands only: SHA-256 of the model file's bytes; None computes it, a
            given value must match the file (so ``--resume`` and every worker use one model).
    """

    hand: str = "free"
    law: str = "exact"
    contacts: int = 2
    trials: int = 50
    seed: int = 0
    max_steps: int = 2000
    tol: float = 1e-4
    finger_radius: float = 0.01
    mu: float = 0.5
    contact: str = "soft"
    edges: int = 8
    solver: str | None = None
    chunk: int = 10
    validate: bool = False
    preset: str = "graspqp"
    table_height: float | None = None
    no_table: bool = False
    restarts: int = 3
    fingertips: tuple[str | tuple[str, ...], ...] | None = None
    fingertip_radius: float | None = None
    hand_sha256: str | None = None

    def __post_init__(self) -> None:
        self._check_hand()
        for name, value, choices in (("law", self.law, LAW_NAMES),
                                     ("contact", self.contact, CONTACT_MODELS), ("preset", self.preset, VALIDATION_PRESETS)):
            if not isinstance(value, str) or value not in choices:
                raise UnknownNameError(name, value, choices)
        if isinstance(self.contacts, bool) or not isinstance(self.contacts, int) or self.contacts not in (2, 3):
            raise InvalidInputError(f"contacts must be 2 or 3, got {self.contacts!r}", "contacts")
        if self.hand == "gripper" and self.contacts != 2:
            raise InvalidInputError("the gripper has two fingers: contacts must be 2", "contacts")
        if self.fingertips is not None and self.contacts != len(self.fingertips):
            raise InvalidInputError(f"contacts {self.contacts} needs {self.contacts} fingertips, fingertips gives "
                                    f"{len(self.fingertips)} (group a virtual finger's names in one tuple)", "contacts")
        for name, low, high in (("trials", 1, MAX_BATCH), ("seed", 0, MAX_SEED), ("max_steps", 0, MAX_STEPS),
                                ("edges", 3, MAX_EDGES), ("chunk", 1, MAX_BATCH), ("restarts", 0, MAX_RESTARTS)):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or not low <= value <= high:
                raise InvalidInputError(f"{name} must be an integer >= {low} and <= {high}, got {value!r}", name)
        if self.solver is not None and (not isinstance(self.solver, str) or not self.solver.strip()):
            raise InvalidInputError(f"solver must be None or a QP backend's name (see mesh-grasp solvers), got "
                                    f"{self.solver!r}", "solver")
        as_positive(self.tol, "tol", high=TOL_MAX)
        as_positive(self.finger_radius, "finger_radius", allow_zero=True, high=LENGTH_MAX)
        as_positive(self.mu, "mu", allow_zero=True, high=MU_MAX)
        for name in ("validate", "no_table"):
            if not isinstance(getattr(self, name), bool):
                raise InvalidInputError(f"{name} must be True or False, got {getattr(self, name)!r}", name)
        self._check_table()

    @property
    def is_model(self) -> bool:
        """Whether ``hand`` is a model file (not one of :data:`HANDS`)."""
        return self.hand not in HANDS

    def _check_hand(self) -> None:
        """``hand`` is a name of :data:`HANDS` or a model file; the model settings go with a model file."""
        if not isinstance(self.hand, str) or (self.hand not in HANDS and not self.hand.lower().endswith(MODEL_SUFFIXES)):
            raise InvalidInputError(f"hand must be one of {', '.join(HANDS)} or a model file "
                                    f"({', '.join(MODEL_SUFFIXES)}), got {self.hand!r}", "hand")
        if not self.is_model:
            for name in MODEL_FIELDS:
                if getattr(self, name) is not None:
                    raise InvalidInputError(f"{name} goes with a model-file hand, not {self.hand!r}", name)
            return
        object.__setattr__(self, "fingertips", _fingertips(self.fingertips))
        if self.fingertip_radius is not None:
            object.__setattr__(self, "fingertip_radius", as_positive(self.fingertip_radius, "fingertip_radius",
                                                                     high=LENGTH_MAX))
        digest = model_sha256(self.hand)
        if self.hand_sha256 is not None and self.hand_sha256 != digest:
            raise InvalidInputError(f"hand_sha256 {self.hand_sha256!r} is not that of {self.hand} ({digest}): the "
                                    "model file changed", "hand_sha256")
        object.__setattr__(self, "hand_sha256", digest)

    def _check_table(self) -> None:
        """The table options are a hand's (free contacts have no hand body to keep above a table)."""
        if self.table_height is not None:
            if self.no_table:
                raise InvalidInputError("table_height and no_table exclude each other", "table_height")
            if (isinstance(self.table_height, bool) or not isinstance(self.table_height, (int, float))
                    or not abs(float(self.table_height)) <= LENGTH_MAX):
                raise InvalidInputError(f"table_height must be a finite number within ±{LENGTH_MAX:g} m, got "
                                        f"{self.table_height!r}", "table_height")
            object.__setattr__(self, "table_height", float(self.table_height))
        if self.hand == "free" and (self.table_height is not None or self.no_table):
            option = "no_table" if self.no_table else "table_height"
            raise InvalidInputError(f"{option} needs hand 'gripper', 'barrett' or a model file (free contacts have no hand "
                                    "body to keep above a table)", option)

    @property
    def table(self) -> str:
        """Where the hand's table is: "object_base" (default), "given" or "none" (and free contacts)."""
        if self.hand == "free" or self.no_table:
            return "none"
        return "object_base" if self.table_height is None else "given"

    def to_dict(self) -> dict[str, Any]:
        """Every setting (the :data:`MODEL_FIELDS` only when set), with ``settings_version``
        (:data:`SETTINGS_VERSION`) and ``table``."""
        fields = {name: value for name, value in asdict(self).items() if name not in MODEL_FIELDS or value is not None}
        return {**fields, "table": self.table, "settings_version": SETTINGS_VERSION}

    def fingerprint(self) -> str:
        """A short hash of every setting and the settings version: a partition written with
        other settings, or by a version whose settings made other rows, is not reused."""
        text = json.dumps(self.to_dict(), sort_keys=True)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _fingertips(value: Any) -> tuple[str | tuple[str, ...], ...]:
    """A model hand's fingertips as a tuple of names or tuples of names (a virtual finger)."""
    def name_or_group(item: Any) -> str | tuple[str, ...]:
        if isinstance(item, str) and item.strip():
            return item
        if isinstance(item, (list, tuple)) and len(item) >= 2 and all(isinstance(n, str) and n.strip() for n in item):
            return tuple(item)
        raise InvalidInputError(f"fingertips: each contact is a name or a tuple of two or more names, got {item!r}",
                                "fingertips")

    if value is None or isinstance(value, str) or not isinstance(value, (list, tuple)) or not 2 <= len(value) <= 3:
        raise InvalidInputError(f"a model-file hand needs fingertips, two or three contacts (names, or tuples of names "
                                f"for a virtual finger), got {value!r}", "fingertips")
    return tuple(name_or_group(item) for item in value)


def model_sha256(path: str) -> str:
    """SHA-256 of a hand model file's bytes.

    Raises:
        HandModelError: the file cannot be read.
    """
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError as error:
        raise HandModelError(path, f"cannot read the model file ({error.strerror or error})") from None
