"""``mesh-grasp validate REPORT.json``: does each grasp of a refine report hold in MuJoCo?

The report (``mesh-grasp refine --json``, schema version 1) is checked against its schema
first; its object is rebuilt from the report's object record (a bundled name, an analytic
spec, or the mesh file it names: as given, else beside the report), its hand from its
settings. Each selected trial's final grasp is simulated (:mod:`graspqp.app.validation`,
the code path ``refine --validate`` takes too) and ``--out`` gets a new report: per trial
the refinement's verdicts beside the physical one, and the hold rates.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any, NoReturn, Sequence, TextIO

from ..exits import EXIT_INPUT, EXIT_OK, CommandError
from ..loading import LoadedObject, load_object
from ..outputs import check_output_paths, print_written, write_outputs
from ..progress import progress_enabled
from ..records import report_header
from ..tables import object_line, print_validation_table, validation_line
from ..validation import check_physics_available, validate_trials, validation_options

__all__ = ["read_refine_report", "report_object", "report_hand", "selected_trials", "run"]


def _refuse_constant(name: str) -> NoReturn:
    raise CommandError(f"the report contains {name}: a mesh-grasp report is strict JSON, every number finite", EXIT_INPUT)


def read_refine_report(path: Path) -> dict[str, Any]:
    """The parsed refine report at ``path``, checked against the refine schema.

    Raises:
        CommandError: EXIT_INPUT for a missing or unreadable file, non-strict JSON (NaN),
            a report of another schema version or command, or one that breaks the schema.
    """
    from ..report import SCHEMA_VERSION, SchemaError, validate_report

    try:
        data = json.loads(path.read_text(encoding="utf-8"), parse_constant=_refuse_constant)
    except FileNotFoundError:
        raise CommandError(f"report not found: {path}", EXIT_INPUT) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise CommandError(f"cannot read {path} as JSON: {error}", EXIT_INPUT) from None
    except CommandError as error:
        raise CommandError(f"{path}: {error}", EXIT_INPUT) from None
    if not isinstance(data, dict) or "schema_version" not in data:
        raise CommandError(f"{path} is not a mesh-grasp report (no schema_version)", EXIT_INPUT)
    if data["schema_version"] != SCHEMA_VERSION:
        raise CommandError(f"{path} has schema_version {data['schema_version']!r}; this mesh-grasp reads version "
                           f"{SCHEMA_VERSION}", EXIT_INPUT)
    if data.get("command") != "refine":
        raise CommandError(f"{path} is a mesh-grasp {data.get('command')!r} report; validate reads the report of "
                           "mesh-grasp refine --json", EXIT_INPUT)
    try:
        validate_report(data)
    except SchemaError as error:
        raise CommandError(f"{path} does not match the refine report schema: {error}", EXIT_INPUT) from None
    if not data["trials"]:
        raise CommandError(f"{path} has no trials", EXIT_INPUT)
    return data


def report_object(info: dict[str, Any], report_path: Path, err: TextIO) -> LoadedObject:
    """The report's object, rebuilt: its spec or bundled name, or its mesh file (as given, else beside the report)."""
    text = info["argument"]
    if info["source"] == "mesh":
        given = Path(info["path"])
        candidates = [given] if given.is_absolute() else [given, report_path.parent / given]
        found = next((candidate for candidate in candidates if candidate.is_file()), None)
        if found is None:
            looked = " or ".join(str(candidate) for candidate in candidates)
            raise CommandError(f"the report's object mesh {info['path']} is missing (looked for {looked}); restore it "
                               "or refine again", EXIT_INPUT)
        text = str(found)
    loaded = load_object(text, info["fingertip_radius"], err)
    if info["faces"] is not None and loaded.info["faces"] != info["faces"]:
        print(f"mesh-grasp: warning: {text} has {loaded.info['faces']} faces, the report's object {info['faces']}: "
              "the mesh changed since the refine run", file=err)
    return loaded


def report_hand(settings: dict[str, Any], fingertip_radius: float) -> Any:
    """The hand the report's trials were refined with (None for free contacts)."""
    if settings["hand"] == "free":
        return None
    from ...hands import TwoFingerGripper

    return TwoFingerGripper(fingertip_radius=fingertip_radius)


def selected_trials(report: dict[str, Any], indices: list[int] | None, path: Path) -> list[dict[str, Any]]:
    """The trial records named by ``--trials`` (default: all), in the order given."""
    trials = report["trials"]
    if indices is None:
        return list(trials)
    by_index = {trial["index"]: trial for trial in trials}
    missing = [index for index in indices if index not in by_index]
    if missing:
        raise CommandError(f"--trials {missing[0]} is not in {path}: it has trials "
                           f"{min(by_index)}-{max(by_index)}", EXIT_INPUT)
    return [by_index[index] for index in indices]


def _trial_record(trial: dict[str, Any], validation: dict[str, Any]) -> dict[str, Any]:
    final = trial["final"]
    return {"index": trial["index"], "converged": trial["converged"], "status": trial["status"],
            "force_closure": final["closure"]["is_force_closure"], "epsilon": final["quality"]["epsilon"],
            "validation": validation}


def run(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    """``mesh-grasp validate``: see the module docstring."""
    check_output_paths(args.out, inputs=(args.report,))
    source = read_refine_report(args.report)
    options = validation_options(args)
    check_physics_available()
    loaded = report_object(source["object"], args.report, err)
    hand = report_hand(source["settings"], loaded.info["fingertip_radius"])
    trials = selected_trials(source, args.trials, args.report)
    if not args.quiet:
        print(f"mesh-grasp validate {args.report}: {object_line(loaded)}\n"
              f"{len(trials)} trial{'s' if len(trials) != 1 else ''}, {'free contacts' if hand is None else hand.describe()}, "
              f"preset {options.preset}", file=out)
    validations, section = validate_trials(loaded.surface, hand, trials, options, err, progress_enabled(args, err))
    if not args.quiet:
        print_validation_table(trials, validations, out)
    print(validation_line(section), file=out)
    report = None
    if args.out is not None:
        report = {
            **report_header("validate", argv),
            "source": {"path": str(args.report), "created": source["created"], "argv": source["argv"],
                       "version": source["tool"]["version"]},
            "refine_settings": source["settings"],
            "object": source["object"],
            "validation": section,
            "trials": [_trial_record(trial, validation) for trial, validation in zip(trials, validations)],
        }
    write_outputs(args.out, report, None, None)
    if not args.quiet:
        print_written(out, args.out)
    return EXIT_OK
