"""``mesh-grasp check OBJECT --points x,y,z ...``: force closure and ε of given contacts.

The points (``--points``, or ``--points-json``: a list, ``{"points": ...}`` or a refine
report's trial) are projected onto the fingertip-centre surface; the closure test and
Ferrari-Canny ε are taken at the physical contacts there.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any, Callable, Sequence, TextIO

import numpy as np

from ..exits import EXIT_INPUT, EXIT_OK, EXIT_USAGE, CommandError
from ..loading import LoadedObject, load_object
from ..outputs import check_output_paths, print_written, write_outputs
from ..records import closure_settings, grasp_record, report_header
from ..tables import closure_line, format_epsilon, object_line, print_projection_table

__all__ = ["FAR_FROM_SURFACE", "MAX_POINTS_JSON_BYTES", "MAX_POINTS_JSON_DEPTH", "parse_point", "read_points_json", "points_from_json", "given_points", "run"]

#: check warns about given points farther than this (times L) from the surface.
FAR_FROM_SURFACE = 0.1
#: The largest --points-json file read (bytes): a refine report of thousands of trials fits.
MAX_POINTS_JSON_BYTES = 64 << 20
#: The deepest JSON nesting --points-json accepts (a refine report is about 6 deep).
MAX_POINTS_JSON_DEPTH = 32


def parse_point(text: str, index: int) -> list[float]:
    """One ``--points`` value, ``x,y,z`` in metres (``;`` also separates)."""
    parts = [part for part in text.replace(";", ",").split(",") if part.strip()]
    try:
        values = [float(part) for part in parts]
    except ValueError:
        raise CommandError(f"--points: point {index} {text!r} is not three numbers x,y,z (metres)", EXIT_INPUT) from None
    if len(values) != 3:
        raise CommandError(f"--points: point {index} {text!r} has {len(values)} numbers; give x,y,z (metres)", EXIT_INPUT)
    if not all(math.isfinite(value) for value in values):
        raise CommandError(f"--points: point {index} {text!r} contains NaN or inf", EXIT_INPUT)
    return values


def read_points_json(path: Path) -> Any:
    """The parsed JSON of ``--points-json``: a regular file of at most MAX_POINTS_JSON_BYTES.

    A device or FIFO (``/dev/zero`` would be read until memory runs out), a larger file,
    or JSON nested deeper than MAX_POINTS_JSON_DEPTH is refused (EXIT_INPUT).
    """
    import json
    import stat

    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):
            raise CommandError(f"--points-json: {path} is not a regular file", EXIT_INPUT)
        with open(path, "rb") as handle:
            data = handle.read(MAX_POINTS_JSON_BYTES + 1)
    except FileNotFoundError:
        raise CommandError(f"--points-json: file not found: {path}", EXIT_INPUT) from None
    except OSError as error:
        raise CommandError(f"--points-json: cannot read {path}: {error.strerror or error}", EXIT_INPUT) from None
    if len(data) > MAX_POINTS_JSON_BYTES:
        raise CommandError(f"--points-json: {path} is larger than {MAX_POINTS_JSON_BYTES >> 20} MiB", EXIT_INPUT)
    if _nesting_depth(data) > MAX_POINTS_JSON_DEPTH:
        raise CommandError(f"--points-json: {path} is nested deeper than {MAX_POINTS_JSON_DEPTH} levels", EXIT_INPUT)
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        raise CommandError(f"--points-json: cannot read {path} as JSON: {error}", EXIT_INPUT) from None


def _nesting_depth(data: bytes) -> int:
    """The deepest bracket nesting of JSON text (brackets inside strings counted too: an upper bound)."""
    text = np.frombuffer(data, dtype=np.uint8)
    step = np.isin(text, (ord("["), ord("{"))).astype(np.int64) - np.isin(text, (ord("]"), ord("}")))
    opened = np.cumsum(step)
    return int(opened.max()) if opened.size else 0


def _report_contacts(path: Path, data: dict[str, Any], trial: int | None) -> Any:
    """The final contacts of trial ``trial`` (default: the best) of a refine report, its shape checked."""
    trials = data["trials"]
    if not trials:
        raise CommandError(f"--points-json: the report {path} has no trials", EXIT_INPUT)
    if trial is None:
        best = (data.get("summary") or {}).get("best_trial") if isinstance(data.get("summary"), dict) else None
        trial = best if isinstance(best, int) and not isinstance(best, bool) else 0
    if not 0 <= trial < len(trials):
        raise CommandError(f"--trial {trial} is out of range: {path} has trials 0-{len(trials) - 1}", EXIT_INPUT)
    record = trials[trial]
    final = record.get("final") if isinstance(record, dict) else None
    if not isinstance(final, dict) or "contacts" not in final:
        raise CommandError(f"--points-json: trial {trial} of {path} has no final contacts (trials[{trial}].final.contacts)",
                           EXIT_INPUT)
    return final["contacts"]


def points_from_json(path: Path, trial: int | None) -> list[Any]:
    """Points from a JSON list, an object with "points" or "contacts", or a refine report."""
    data = read_points_json(path)
    if isinstance(data, dict) and data.get("command") == "refine":
        if not isinstance(data.get("trials"), list):
            raise CommandError(f"--points-json: the report {path} has no list of trials", EXIT_INPUT)
        return _report_contacts(path, data, trial)
    if isinstance(data, dict):
        for key in ("contacts", "points"):
            if key in data:
                return data[key]
        raise CommandError(f"--points-json: {path} has neither 'points' nor 'contacts'", EXIT_INPUT)
    return data


def given_points(args: argparse.Namespace) -> np.ndarray:
    """The (k, 3) points of ``--points`` or ``--points-json``, at least two, all finite."""
    if (args.points is None) == (args.points_json is None):
        raise CommandError("check needs exactly one of --points x,y,z ... or --points-json FILE", EXIT_USAGE)
    if args.trial is not None and args.points_json is None:
        raise CommandError("--trial picks a trial of a --points-json report; it cannot go with --points", EXIT_USAGE)
    if args.points is not None:
        rows = [parse_point(text, index) for index, text in enumerate(args.points)]
    else:
        rows = points_from_json(args.points_json, args.trial)
    try:
        points = np.asarray(rows, dtype=np.float64)
    except (TypeError, ValueError):
        raise CommandError("the points must be a list of [x, y, z] numbers", EXIT_INPUT) from None
    if points.ndim != 2 or points.shape[1] != 3:
        raise CommandError(f"the points must be a list of [x, y, z]; got shape {points.shape}", EXIT_INPUT)
    if not np.all(np.isfinite(points)):
        raise CommandError("the points contain NaN or inf", EXIT_INPUT)
    if points.shape[0] < 2:
        raise CommandError(f"a grasp needs at least two contacts, got {points.shape[0]}", EXIT_INPUT)
    return points


def _warn_far_points(query: Any, surface: Any, err: TextIO) -> None:
    far = np.abs(query.distance) > FAR_FROM_SURFACE * surface.characteristic_length
    for index in np.flatnonzero(far):
        print(
            f"mesh-grasp: warning: point {index} is {abs(query.distance[index]):.3g} m from the fingertip-centre "
            f"surface (more than {FAR_FROM_SURFACE:g} L); it was projected onto the object",
            file=err,
        )


def _figure(args: argparse.Namespace, loaded: LoadedObject, query: Any, given: np.ndarray, grasp: dict[str, Any]) -> Callable[[Path], None]:
    """What ``--plot`` draws: the given points, their contacts, normals and friction cones."""

    def draw(path: Path) -> None:
        from ..plots import plot_grasp

        verdict = "force closure" if grasp["closure"]["is_force_closure"] else "not force closure"
        title = f"{verdict}, ε = {format_epsilon(grasp['quality']['epsilon'])} ({args.contact}, μ = {args.mu:g})"
        label = loaded.info["argument"] if loaded.info["source"] != "analytic" else ""
        plot_grasp(path, loaded.surface, query.contact, query.normal, given=given, mu=args.mu, title=title, label=label)

    return draw


def run(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    """``mesh-grasp check``: see the module docstring."""
    from ...refinement.closure import grasp_closure
    from ...residuals import residuals_from_surface

    given = given_points(args)
    check_output_paths(args.json, args.plot, inputs=(args.object, args.points_json))
    loaded = load_object(args.object, args.finger_radius, err)
    surface = loaded.surface
    query = surface.query(given)
    _warn_far_points(query, surface, err)
    verdicts, qualities = grasp_closure(surface, query.contact[None], query.normal[None], closure_settings(args))
    residuals = residuals_from_surface(query, 1, surface.characteristic_length)
    force_error, moment_error = float(residuals.force_error[0]), float(residuals.moment_error[0])
    grasp = grasp_record(query.point, query.contact, query.normal, force_error, moment_error, verdicts[0], qualities[0])
    if not args.quiet:
        print(f"mesh-grasp check {object_line(loaded)}", file=out)
        print_projection_table(given, query, force_error, moment_error, out)
    print(closure_line(grasp, args.contact, args.mu, args.edges), file=out)
    report = None
    if args.json is not None:
        report = {
            **report_header("check", argv),
            "settings": {"mu": args.mu, "contact_model": args.contact, "friction_edges": args.edges},
            "object": loaded.info,
            "given": given,
            "distance": query.distance,
            "grasp": grasp,
        }
    write_outputs(args.json, report, args.plot, _figure(args, loaded, query, given, grasp))
    if not args.quiet:
        print_written(out, args.json, args.plot)
    return EXIT_OK
