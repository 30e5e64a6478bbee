"""The JSON report of ``mesh-grasp``: its schema, its validator, and its atomic writer.

Every report is one JSON object with ``schema_version`` (an integer, :data:`SCHEMA_VERSION`)
and ``command`` ("refine", "check" or "solvers"); the rest depends on the command and is
described, field by field, by :data:`SCHEMAS` (a subset of JSON Schema: ``type``,
``required``, ``properties``, ``items``, ``enum``, ``minimum``, ``description``).
``docs/json_schema.md`` is generated from it (:func:`schema_markdown`) and a test keeps the
two equal, so the documentation cannot drift from what is written.

Stability: see :data:`STABILITY`.

Conventions: SI units (metres); arrays of points are lists of ``[x, y, z]``; a number that
is not finite (an LP margin of −inf when no equilibrium exists) is written as ``null``,
so every report is strict JSON (``allow_nan=False``).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np

__all__ = [
    "SCHEMA_VERSION",
    "SCHEMAS",
    "STABILITY",
    "SchemaError",
    "jsonable",
    "schema_markdown",
    "validate_report",
    "dump_report",
    "atomic_write",
    "AtomicOutputs",
]

SCHEMA_VERSION = 1
"""Incremented whenever a field is removed, renamed or changes meaning (never for additions)."""

STABILITY = (
    "Within one `schema_version` fields are only ever added; a field is never removed, renamed or given "
    "a new meaning or unit without incrementing `schema_version`. Readers should ignore fields they do not know."
)


class SchemaError(ValueError):
    """A report does not match :data:`SCHEMAS` (the message gives the JSON path)."""


# --------------------------------------------------------------------------- schema pieces


def _number(description: str, nullable: bool = False, minimum: float | None = None) -> dict[str, Any]:
    node: dict[str, Any] = {"type": ["number", "null"] if nullable else "number", "description": description}
    if minimum is not None:
        node["minimum"] = minimum
    return node


def _integer(description: str, nullable: bool = False, minimum: int | None = None) -> dict[str, Any]:
    node: dict[str, Any] = {"type": ["integer", "null"] if nullable else "integer", "description": description}
    if minimum is not None:
        node["minimum"] = minimum
    return node


def _string(description: str, nullable: bool = False, enum: list[str] | None = None) -> dict[str, Any]:
    node: dict[str, Any] = {"type": ["string", "null"] if nullable else "string", "description": description}
    if enum is not None:
        node["enum"] = enum
    return node


def _boolean(description: str, nullable: bool = False) -> dict[str, Any]:
    return {"type": ["boolean", "null"] if nullable else "boolean", "description": description}


def _object(description: str, properties: dict[str, Any], nullable: bool = False, required: list[str] | None = None) -> dict[str, Any]:
    return {
        "type": ["object", "null"] if nullable else "object",
        "description": description,
        "required": list(properties) if required is None else required,
        "properties": properties,
    }


def _array(description: str, items: dict[str, Any], nullable: bool = False) -> dict[str, Any]:
    return {"type": ["array", "null"] if nullable else "array", "description": description, "items": items}


def _vector3(description: str) -> dict[str, Any]:
    return _array(description, {"type": "number", "description": "coordinate"})


def _points(description: str) -> dict[str, Any]:
    return _array(description, _vector3("[x, y, z]"))


_TOOL = _object(
    "The program that wrote the report.",
    {
        "name": _string('Always "mesh-grasp".'),
        "version": _string("graspqp version."),
    },
)

_HEADER = {
    "schema_version": _integer(f"Schema version; this document describes version {SCHEMA_VERSION}.", minimum=1),
    "command": _string("The subcommand that wrote the report.", enum=["refine", "check", "solvers"]),
    "tool": _TOOL,
    "argv": _array("The command-line arguments after the program name.", {"type": "string", "description": "argument"}),
    "created": _string("UTC time the report was written, ISO 8601."),
}

_OBJECT = _object(
    "The object the contacts are on.",
    {
        "argument": _string("OBJECT as given on the command line (after defaulting)."),
        "source": _string(
            "analytic: a spec such as sphere:0.05; bundled: a mesh shipped in meshes/; mesh: a mesh file.",
            enum=["analytic", "bundled", "mesh"],
        ),
        "path": _string("The mesh file read (null for analytic objects).", nullable=True),
        "description": _string("One line naming the surface and its size (Surface.describe())."),
        "fingertip_radius": _number("rho, metres: the fingertip centres move on the object offset by rho.", minimum=0),
        "characteristic_length": _number(
            "L, metres: the largest distance from the centroid to the surface. Moment errors are ‖m‖/L and "
            "closure torques are divided by L.",
            minimum=0,
        ),
        "centroid": _vector3("Object centroid (torque reference for epsilon), metres."),
        "bounds": _array("Axis-aligned bounds of the fingertip-centre surface: [min xyz, max xyz], metres.", _vector3("corner")),
        "faces": _integer("Triangle count of the mesh (null for analytic objects).", nullable=True),
        "repairs": _array(
            "What was repaired on loading (each a warning that was also printed); empty when nothing was.",
            {"type": "string", "description": "repair"},
        ),
    },
)

_CLOSURE_SETTINGS = {
    "mu": _number("Coulomb friction coefficient mu of the closure test.", minimum=0),
    "contact_model": _string("soft: torsional friction about the normal too; hard: point contact with friction.", enum=["soft", "hard"]),
    "friction_edges": _integer("Edges of the linearized friction cone.", minimum=3),
}

_CLOSURE = _object(
    "Force-closure verdict (graspqp.closure.force_closure) at the physical contacts, torques about the object "
    "centroid over L.",
    {
        "is_force_closure": _boolean("rank W = 6 and the LP margin t* > 0."),
        "margin": _number("LP margin t* (null when no equilibrium exists, i.e. t* = -inf).", nullable=True),
        "rank": _integer("Rank of the primitive wrench matrix W (6 is full).", minimum=0),
        "status": _string("force_closure, rank_deficient, margin_not_positive or lp_infeasible."),
        "solver": _string("LP backend whose answer passed graspqp's re-check (null when no LP was needed).", nullable=True),
    },
)

_QUALITY = _object(
    "Ferrari-Canny epsilon (graspqp.closure.ferrari_canny), same wrench space as the closure test.",
    {
        "epsilon": _number("Distance from the origin to the boundary of conv W (0 when not force closure); dimensionless.", minimum=0),
        "status": _string("ok, not_force_closure or degenerate_hull."),
    },
)


def _grasp(description: str) -> dict[str, Any]:
    return _object(
        description,
        {
            "points": _points("Fingertip centres (on the offset surface), metres."),
            "contacts": _points("Physical contact points on the object, metres."),
            "normals": _points("Outward unit normals at the contacts."),
            "force_error": _number("‖f‖ = ||sum of normals||.", minimum=0),
            "moment_error": _number("‖m‖ / L, m the moment of the normals about the contact centroid.", minimum=0),
            "closure": _CLOSURE,
            "quality": _QUALITY,
        },
    )


_TRIAL = _object(
    "One refinement from one random start.",
    {
        "index": _integer("Trial number, from 0.", minimum=0),
        "converged": _boolean("‖f‖ <= tol and ‖m‖/L <= tol were reached within max_steps."),
        "status": _string(
            'How the run ended: "converged", "max_steps"; with a hand also "off_surface" (residuals vanish '
            'but a limit keeps a fingertip off the surface) or "solver_failed" (no backend solved a step; '
            "the run stopped there, see details.message)."
        ),
        "steps": _integer("Iterations taken.", minimum=0),
        "initial": _grasp("The grasp at the random start."),
        "final": _grasp("The grasp at the end of the run."),
        "history": _object(
            "Residuals per iteration, entry 0 the start (length steps + 1).",
            {
                "force_error": _array("‖f‖ per iteration.", {"type": "number", "description": "‖f‖"}),
                "moment_error": _array("‖m‖/L per iteration.", {"type": "number", "description": "‖m‖/L"}),
            },
        ),
        "limits": _object(
            "The hand's limits during the run (null with --hand free: free contacts have none).",
            {
                "binding": _array("Limit rows binding (active) at the last step.", {"type": "string", "description": "row label"}),
                "binding_steps": {"type": "object", "description": "Per row label, the number of steps at which it was binding."},
                "collisions": _array(
                    "Rows that were violated at some step (a collision or aperture limit already crossed, met "
                    "with slack); empty when the hand never hit anything.",
                    {"type": "string", "description": "row label"},
                ),
                "max_slack": _number("Largest slack used on a violated row, in the row's units (0 if none).", minimum=0),
                "fingertip_distance": _array(
                    "Signed distance of each final fingertip centre from the surface, metres.",
                    {"type": "number", "description": "distance"},
                    nullable=True,
                ),
            },
            nullable=True,
        ),
        "solver": _object(
            "Step-QP statistics (null with --hand free: free contacts pose no QP).",
            {
                "name": _string("QP backend that answered most steps.", nullable=True),
                "solves": _integer("Step QPs solved.", minimum=0),
                "fallbacks": _integer("Steps where a backend's answer failed graspqp's re-check and the next one was tried.", minimum=0),
                "solve_time": _number("Total build+solve time in the backend, seconds.", minimum=0),
                "build_time": _number("Total time building the step QPs, seconds.", minimum=0),
                "check_time": _number("Total time re-checking the answers, seconds.", minimum=0),
                "chain": _array("The backends in the order they are tried.", {"type": "string", "description": "backend"}),
            },
            nullable=True,
        ),
        "details": {
            "type": "object",
            "description": "Stepper-specific records (with a hand: its description, the limits, the stepper's status and "
            "message), passed through as given; may be empty.",
        },
    },
)

_SUMMARY = _object(
    "Totals over the trials.",
    {
        "trials": _integer("Number of trials.", minimum=0),
        "converged": _integer("Trials that converged.", minimum=0),
        "force_closure_initial": _integer("Trials whose random start was already force closure.", minimum=0),
        "force_closure": _integer("Trials whose final grasp is force closure.", minimum=0),
        "median_steps": _number("Median steps over all trials (null with no trials).", nullable=True),
        "median_epsilon": _number("Median final epsilon over all trials (null with no trials).", nullable=True),
        "best_trial": _integer("Trial with the largest final epsilon (null when no final grasp is force closure).", nullable=True),
        "best_epsilon": _number("That trial's epsilon (null when no final grasp is force closure).", nullable=True),
        "wall_time": _number("Seconds spent refining and scoring (not loading the object).", minimum=0),
    },
)

REFINE_SCHEMA = _object(
    "mesh-grasp refine --json: random starts refined by a control law, each scored by force closure and epsilon.",
    {
        **_HEADER,
        "settings": _object(
            "The settings of the run.",
            {
                "law": _string("Control law.", enum=["exact", "approximate", "switching", "force", "moment"]),
                "hand": _string("free: free-floating contacts (paper, Experiment 1); gripper: two-finger gripper.", enum=["free", "gripper"]),
                "contacts": _integer("Contacts per grasp.", minimum=2),
                "trials": _integer("Random starts.", minimum=1),
                "seed": _integer(
                    "Seed of the random starts: surface.sample(trials * contacts, rng=seed); with the gripper, pairs "
                    "outside its aperture range are redrawn from the same generator (graspqp.cli.gripper_starts)."
                ),
                "solver": _string("QP backend of the step QP (null when no QP is posed).", nullable=True),
                "tol": _number("Convergence tolerance on ‖f‖ and ‖m‖/L.", minimum=0),
                "max_steps": _integer("Iteration budget per trial.", minimum=0),
                "step": _number("Step size h (each iteration moves contacts by h L u).", minimum=0),
                "max_move": _number("Cap on a contact's move per iteration, as a fraction of L.", minimum=0),
                **_CLOSURE_SETTINGS,
            },
        ),
        "object": _OBJECT,
        "trials": _array("One entry per trial, in order.", _TRIAL),
        "summary": _SUMMARY,
    },
)

CHECK_SCHEMA = _object(
    "mesh-grasp check --json: force closure and epsilon of given contacts, after projecting them onto the object.",
    {
        **_HEADER,
        "settings": _object("The closure model.", dict(_CLOSURE_SETTINGS)),
        "object": _OBJECT,
        "given": _points("The points as given, metres."),
        "distance": _array(
            "Signed distance of each given point from the fingertip-centre surface, metres (+ outside).",
            {"type": "number", "description": "distance"},
        ),
        "grasp": _grasp("The projected grasp: contacts on the object, their normals, residuals, closure and epsilon."),
    },
)

SOLVERS_SCHEMA = _object(
    "mesh-grasp solvers --json: the backends installed here.",
    {
        **_HEADER,
        "qp": _object(
            "Step-QP backends (graspqp.solvers.qp).",
            {
                "installed": _array("Installed backends, in preference order.", {"type": "string", "description": "name"}),
                "default": _string("The backend used when --solver is not given (null if none is installed).", nullable=True),
            },
        ),
        "lp": _object(
            "Force-closure LP backends (graspqp.solvers.lp).",
            {
                "installed": _array("Installed backends, in preference (and fallback) order.", {"type": "string", "description": "name"}),
                "default": _string("The backend tried first (null if none is installed).", nullable=True),
            },
        ),
    },
)

SCHEMAS: dict[str, dict[str, Any]] = {"refine": REFINE_SCHEMA, "check": CHECK_SCHEMA, "solvers": SOLVERS_SCHEMA}
"""The schema of each command's report, keyed by ``command``."""


# --------------------------------------------------------------------------- validation

_TYPE_CHECKS = {
    "object": lambda value: isinstance(value, dict),
    "array": lambda value: isinstance(value, list),
    "string": lambda value: isinstance(value, str),
    "boolean": lambda value: isinstance(value, bool),
    "integer": lambda value: isinstance(value, int) and not isinstance(value, bool),
    "number": lambda value: isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value),
    "null": lambda value: value is None,
}


def _validate(value: Any, schema: Mapping[str, Any], path: str) -> None:
    kinds = schema.get("type")
    if kinds is not None:
        kinds = [kinds] if isinstance(kinds, str) else kinds
        if not any(_TYPE_CHECKS[kind](value) for kind in kinds):
            raise SchemaError(f"{path}: expected {' or '.join(kinds)}, got {type(value).__name__} {value!r:.60}")
    if value is None:
        return
    if "enum" in schema and value not in schema["enum"]:
        raise SchemaError(f"{path}: {value!r} is not one of {schema['enum']}")
    if "minimum" in schema and value < schema["minimum"]:
        raise SchemaError(f"{path}: {value!r} is below the minimum {schema['minimum']}")
    if isinstance(value, dict):
        for key in schema.get("required", ()):
            if key not in value:
                raise SchemaError(f"{path}: missing required field {key!r}")
        for key, child in schema.get("properties", {}).items():
            if key in value:
                _validate(value[key], child, f"{path}.{key}")
    if isinstance(value, list) and "items" in schema:
        for index, item in enumerate(value):
            _validate(item, schema["items"], f"{path}[{index}]")


def validate_report(report: Any) -> None:
    """Raise :class:`SchemaError` unless ``report`` (parsed JSON) matches its command's schema."""
    if not isinstance(report, dict):
        raise SchemaError(f"$: a report is a JSON object, got {type(report).__name__}")
    if report.get("schema_version") != SCHEMA_VERSION:
        raise SchemaError(f"$.schema_version: expected {SCHEMA_VERSION}, got {report.get('schema_version')!r}")
    command = report.get("command")
    if command not in SCHEMAS:
        raise SchemaError(f"$.command: expected one of {sorted(SCHEMAS)}, got {command!r}")
    _validate(report, SCHEMAS[command], "$")


# --------------------------------------------------------------------------- documentation


def _rows(schema: Mapping[str, Any], path: str) -> Iterator[tuple[str, str, str]]:
    kinds = schema.get("type", "any")
    kinds = [kinds] if isinstance(kinds, str) else list(kinds)
    kind = " or ".join(kinds)
    description = schema.get("description", "")
    if "enum" in schema:
        description += " One of: " + ", ".join(f"`{value}`" for value in schema["enum"]) + "."
    if "items" in schema and schema["items"].get("type") != "object":
        inner = schema["items"]
        while "items" in inner:
            kind += " of array"
            inner = inner["items"]
        kind += f" of {inner.get('type', 'any')}"
    yield path, kind, description
    if "items" in schema and schema["items"].get("type") == "object":
        yield from _rows_of_properties(schema["items"], f"{path}[]")
    yield from _rows_of_properties(schema, path)


def _rows_of_properties(schema: Mapping[str, Any], path: str) -> Iterator[tuple[str, str, str]]:
    for key, child in schema.get("properties", {}).items():
        yield from _rows(child, f"{path}.{key}" if path else key)


def schema_markdown() -> str:
    """The field tables of every command's report, as Markdown (``docs/json_schema.md``)."""
    parts = [
        "# The `mesh-grasp --json` report",
        "",
        "<!-- Generated by `python -m graspqp.report > docs/json_schema.md`; edit graspqp/report.py, not this file. -->",
        "",
        f"Schema version **{SCHEMA_VERSION}**. {STABILITY}",
        "",
        "Every report is one JSON object with `schema_version` and `command`. SI units (metres); "
        "points are `[x, y, z]` lists; non-finite numbers are written as `null`, so the file is strict JSON. "
        "The file is written atomically: it is either absent or complete. "
        "`graspqp.report.validate_report(json.load(f))` checks a report against this schema.",
        "",
    ]
    for command, schema in SCHEMAS.items():
        parts += [f"## `mesh-grasp {command}`", "", schema["description"], "", "| field | type | meaning |", "|---|---|---|"]
        for path, kind, description in _rows_of_properties(schema, ""):
            escaped = description.replace("|", "\\|")
            parts.append(f"| `{path}` | {kind} | {escaped} |")
        parts.append("")
    return "\n".join(parts)


# --------------------------------------------------------------------------- writing


def jsonable(value: Any) -> Any:
    """``value`` with numpy arrays and scalars turned into lists and numbers, non-finite floats into None."""
    if isinstance(value, dict):
        return {str(key): jsonable(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(item) for item in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        number = float(value)
        return number if math.isfinite(number) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


def _format(value: Any, indent: int) -> str:
    # Objects and lists of containers are indented one item a line; lists of plain values
    # (a point, a residual history) stay on one line, so a report stays readable.
    pad, inner = " " * indent, " " * (indent + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(key)}: {_format(item, indent + 1)}" for key, item in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(value, list) and any(isinstance(item, (dict, list)) for item in value):
        items = [f"{inner}{_format(item, indent + 1)}" for item in value]
        return "[\n" + ",\n".join(items) + f"\n{pad}]"
    return json.dumps(value, allow_nan=False, separators=(", ", ": "))


def dump_report(report: Mapping[str, Any]) -> str:
    """The report as strict JSON text (no NaN or inf), with a final newline."""
    return _format(jsonable(report), 0) + "\n"


def _default_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _temporary_beside(path: Path) -> Path:
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    return Path(name)


class AtomicOutputs:
    """Output files that appear together, complete, or not at all.

    ``reserve(path)`` returns a temporary path in the same directory (so the final
    ``os.replace`` is atomic on one file system); write there. ``commit()`` moves every
    temporary file to its destination; leaving the ``with`` block without committing (an
    error, Ctrl-C) deletes them, so a failed run leaves no partial output behind.
    """

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path]] = []

    def reserve(self, path: str | os.PathLike[str]) -> Path:
        destination = Path(path)
        temporary = _temporary_beside(destination)
        self._pending.append((temporary, destination))
        return temporary

    def commit(self) -> None:
        mode = _default_file_mode()
        for temporary, destination in self._pending:
            os.chmod(temporary, mode)  # mkstemp makes 0600 files; give the usual umask-based mode
            os.replace(temporary, destination)
        self._pending.clear()

    def discard(self) -> None:
        for temporary, _ in self._pending:
            try:
                temporary.unlink()
            except FileNotFoundError:
                pass
        self._pending.clear()

    def __enter__(self) -> "AtomicOutputs":
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self.discard()


def atomic_write(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace`` (never half-written)."""
    with AtomicOutputs() as outputs:
        temporary = outputs.reserve(path)
        temporary.write_text(text, encoding="utf-8")
        outputs.commit()


if __name__ == "__main__":
    print(schema_markdown(), end="")
