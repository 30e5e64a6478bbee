"""The ``mesh-grasp`` command line.

``mesh-grasp refine [OBJECT]``
    Refine grasps from random starts on OBJECT and print, per trial, whether it converged,
    its steps, final residuals, force-closure verdict and ε; ``--json`` and ``--plot``
    write a report and a figure.
``mesh-grasp check OBJECT --points x,y,z x,y,z ...``
    Project given contacts onto OBJECT and report force closure and ε.
``mesh-grasp solvers``
    The QP and LP backends installed here and the default of each.
``mesh-grasp bench``
    A quick solver comparison: a few recorded step QPs and closure LPs solved by every
    installed backend, re-checked and timed (:mod:`graspqp.bench`; the full report is
    ``benchmarks/solvers.py``).

OBJECT is a mesh file (STL/OBJ/PLY/GLB), a bundled mesh name (``towel_roll``) or an
analytic spec (``sphere:R``, ``ellipsoid:a,b,c``, ``box:x,y,z``, ``cylinder:R,H``, metres).

Errors end the command with one line on stderr and the exit code of :data:`EXIT_CODES`
(never a traceback, except for a bug: set ``MESH_GRASP_TRACEBACK=1`` to see it). Output
files are written atomically, together, at the end: a failed run leaves none behind.

Start-up is kept short (a grasp command should answer in about a second): this module
imports only numpy and the core; trimesh, matplotlib, the closure LP and QP backends are
imported by the commands that need them, and cvxpy and qpsolvers never at start.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Callable, Iterator, Sequence, TextIO

import numpy as np

from .errors import GraspQPError, GraspQPWarning, InvalidInputError, MeshError, NoSolutionFound, SolverNotAvailable

__all__ = ["EXIT_CODES", "CommandError", "build_parser", "main"]

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_USAGE = 2
EXIT_INPUT = 3
EXIT_SOLVER = 4
EXIT_OUTPUT = 5
EXIT_INTERRUPTED = 130

EXIT_CODES: dict[int, str] = {
    EXIT_OK: "success (also when some trials did not converge: the report says which)",
    EXIT_INTERNAL: "internal error (a bug: please report it; MESH_GRASP_TRACEBACK=1 shows the traceback)",
    EXIT_USAGE: "bad usage: unknown or malformed option, impossible combination, feature not available yet",
    EXIT_INPUT: "bad input: missing, unreadable, empty or unrepairable mesh; bad spec; bad or NaN points",
    EXIT_SOLVER: (
        "solver failure: no backend's answer passed graspqp's re-check (a run whose hand stopped at an "
        "unsolved step QP still writes its complete report, trial status solver_failed), or a backend is not installed"
    ),
    EXIT_OUTPUT: "an output file (--json, --plot) cannot be written",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C)",
}
"""Every exit code of ``mesh-grasp`` and what it means (also listed by ``--help``)."""

#: OBJECT when none is given: the paper's towel roll (cylinder, 0.10 m x 0.20 m).
DEFAULT_OBJECT = "towel_roll"
#: Used instead when the bundled meshes are absent (an installed wheel without meshes/).
DEFAULT_ANALYTIC_OBJECT = "cylinder:0.05,0.2"
LAWS = ("exact", "approximate", "switching", "force", "moment")
HANDS = ("free", "gripper")
DEFAULT_FINGER_RADIUS = 0.01
DEFAULT_MU = 0.5
DEFAULT_TRIALS = 5
#: Free-contact trials are refined in batches of this size (one vectorized loop each);
#: fixed, so the results do not depend on whether a progress bar is shown.
TRIAL_BATCH = 10


class CommandError(Exception):
    """An error the command reports as one line and an exit code (see :data:`EXIT_CODES`)."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.code = code


# --------------------------------------------------------------------------- option types


def _number(text: str, *, minimum: float, strict: bool, integer: bool = False) -> Any:
    try:
        value = int(text) if integer else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if integer else 'a number'}") from None
    bad = not math.isfinite(value) or value < minimum or (strict and value == minimum)
    if bad:
        raise argparse.ArgumentTypeError(f"{text!r} must be finite and {'>' if strict else '>='} {minimum:g}")
    return value


def _positive_float(text: str) -> float:
    return _number(text, minimum=0.0, strict=True)


def _nonnegative_float(text: str) -> float:
    return _number(text, minimum=0.0, strict=False)


def _positive_int(text: str) -> int:
    return _number(text, minimum=1, strict=False, integer=True)


def _nonnegative_int(text: str) -> int:
    return _number(text, minimum=0, strict=False, integer=True)


def _cone_edges(text: str) -> int:
    return _number(text, minimum=3, strict=False, integer=True)


def _output_path(text: str) -> Path:
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a directory; give a file name")
    return path


# --------------------------------------------------------------------------- the object


@dataclass
class LoadedObject:
    """A surface and what the report says about where it came from."""

    surface: Any
    info: dict[str, Any] = field(default_factory=dict)


@contextlib.contextmanager
def _reported_warnings(stream: TextIO, collected: list[str]) -> Iterator[None]:
    """Show each GraspQPWarning as one ``mesh-grasp: warning:`` line and collect its text."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GraspQPWarning)
        yield
    for warning in caught:
        if issubclass(warning.category, GraspQPWarning):
            text = " ".join(str(warning.message).split())
            if text not in collected:
                collected.append(text)
                print(f"mesh-grasp: warning: {text}", file=stream)
        else:
            warnings.showwarning(warning.message, warning.category, warning.filename, warning.lineno)


def _default_object() -> str:
    from .geometry.meshes import bundled_meshes

    return DEFAULT_OBJECT if DEFAULT_OBJECT in bundled_meshes() else DEFAULT_ANALYTIC_OBJECT


def load_object(text: str, finger_radius: float, stream: TextIO = sys.stderr) -> LoadedObject:
    """The surface for OBJECT, with the report's ``object`` fields.

    Raises:
        CommandError: EXIT_INPUT for a bad spec or an unusable mesh.
    """
    from .geometry.meshes import bundled_meshes
    from .surfaces.load import load_surface

    repairs: list[str] = []
    try:
        with _reported_warnings(stream, repairs):
            surface = load_surface(text, finger_radius)
    except (MeshError, InvalidInputError) as error:
        raise CommandError(str(error), EXIT_INPUT) from None
    bundled = bundled_meshes()
    is_mesh = hasattr(surface, "mesh") or type(surface).__name__ == "OffsetSurface"
    if Path(text).exists():
        source, path = "mesh", str(Path(text))
    elif text in bundled:
        source, path = "bundled", str(bundled[text])
    else:
        source, path = "analytic", None
    faces = None
    if is_mesh:
        faces = int(len(surface.to_mesh().faces))
    info = {
        "argument": text,
        "source": source,
        "path": path,
        "description": surface.describe(),
        "fingertip_radius": float(surface.fingertip_radius),
        "characteristic_length": float(surface.characteristic_length),
        "centroid": surface.centroid,
        "bounds": surface.bounds,
        "faces": faces,
        "repairs": repairs,
    }
    return LoadedObject(surface, info)


# --------------------------------------------------------------------------- progress


class Progress:
    """A one-line progress bar on a terminal stream; silent when disabled."""

    def __init__(self, total: int, stream: TextIO, enabled: bool, label: str = "trials") -> None:
        self.total = total
        self.stream = stream
        self.enabled = enabled and total > 1
        self.label = label
        self.done = 0
        self.start = time.perf_counter()

    def advance(self, count: int = 1) -> None:
        if not self.enabled:
            return
        self.done = min(self.total, self.done + count)
        width = 30
        filled = int(round(width * self.done / self.total))
        elapsed = time.perf_counter() - self.start
        bar = "#" * filled + "-" * (width - filled)
        self.stream.write(f"\r[{bar}] {self.done}/{self.total} {self.label}  {elapsed:5.1f} s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\r" + " " * 70 + "\r")
            self.stream.flush()


def _progress_enabled(args: argparse.Namespace, stream: TextIO) -> bool:
    return not args.quiet and hasattr(stream, "isatty") and stream.isatty()


# --------------------------------------------------------------------------- helpers


def _closure_settings(args: argparse.Namespace) -> Any:
    from .refine import ClosureSettings

    return ClosureSettings(mu=args.mu, contact=args.contact, edges=args.edges)


def _score(surface: Any, contacts: np.ndarray, normals: np.ndarray, settings: Any) -> list[Any]:
    """Closure verdict and ε of (B, k, 3) grasps, judged exactly as refine() judges its results."""
    from .refine import evaluate_closure

    grasps = [SimpleNamespace(contacts=c, normals=n, closure=None, quality=None) for c, n in zip(contacts, normals)]
    evaluate_closure(surface, grasps, settings)
    return grasps


def _check_output_paths(*paths: Path | None) -> None:
    for path in paths:
        if path is None:
            continue
        parent = path.parent if str(path.parent) else Path(".")
        if not parent.is_dir():
            raise CommandError(f"cannot write {path}: directory {parent} does not exist", EXIT_OUTPUT)
        if not os.access(parent, os.W_OK):
            raise CommandError(f"cannot write {path}: directory {parent} is not writable", EXIT_OUTPUT)


def _write_outputs(json_path: Path | None, report: dict[str, Any] | None, plot_path: Path | None, draw: Callable[[Path], None] | None) -> None:
    """Write the report and the figure through temporary files, then move both into place."""
    from .report import AtomicOutputs, dump_report

    if json_path is None and plot_path is None:
        return
    try:
        with AtomicOutputs() as outputs:
            if plot_path is not None and draw is not None:
                draw(outputs.reserve(plot_path))
            if json_path is not None and report is not None:
                outputs.reserve(json_path).write_text(dump_report(report), encoding="utf-8")
            outputs.commit()
    except OSError as error:
        raise CommandError(f"cannot write output: {error}", EXIT_OUTPUT) from None


def _header(command: str, argv: Sequence[str]) -> dict[str, Any]:
    from . import __version__
    from .report import SCHEMA_VERSION

    return {
        "schema_version": SCHEMA_VERSION,
        "command": command,
        "tool": {"name": "mesh-grasp", "version": __version__},
        "argv": list(argv),
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def _grasp_record(points: np.ndarray, contacts: np.ndarray, normals: np.ndarray, force_error: float, moment_error: float, scored: Any) -> dict[str, Any]:
    closure, quality = scored.closure, scored.quality
    return {
        "points": points,
        "contacts": contacts,
        "normals": normals,
        "force_error": float(force_error),
        "moment_error": float(moment_error),
        "closure": {
            "is_force_closure": bool(closure.is_force_closure),
            "margin": float(closure.margin),
            "rank": int(closure.rank),
            "status": closure.status,
            "solver": closure.solver,
        },
        "quality": {"epsilon": float(quality.epsilon), "status": quality.status},
    }


def _object_line(loaded: LoadedObject) -> str:
    info = loaded.info
    where = {"bundled": "bundled mesh", "mesh": "mesh", "analytic": "analytic"}[info["source"]]
    name = info["argument"] if info["source"] != "analytic" else info["description"]
    extra = f", {info['faces']} faces" if info["faces"] is not None else ""
    return f"{name} ({where}{extra}, rho = {info['fingertip_radius']:g} m, L = {info['characteristic_length']:.4g} m)"


def _format_epsilon(value: float) -> str:
    if value == 0:
        return "0"
    return f"{value:.4f}" if value >= 1e-4 else f"{value:.1e}"


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


# --------------------------------------------------------------------------- refine


def _make_hand(args: argparse.Namespace) -> Any:
    """None for free contacts, else the hand (default geometry, fingertips of --finger-radius)."""
    if args.hand == "free":
        return None
    if args.contacts != 2:
        raise CommandError(
            f"--hand gripper has two fingers: --contacts {args.contacts} needs --hand free", EXIT_USAGE
        )
    from .hands import TwoFingerGripper

    try:
        return TwoFingerGripper(fingertip_radius=args.finger_radius)
    except InvalidInputError as error:
        raise CommandError(f"--hand gripper with --finger-radius {args.finger_radius:g}: {error}", EXIT_USAGE) from None


#: Redraws allowed per wanted gripper start before giving up (pairs out of the aperture range).
MAX_START_REDRAWS = 50


def gripper_starts(surface: Any, hand: Any, count: int, seed: int) -> np.ndarray:
    """(count, n) random starting configurations of a two-finger hand on ``surface``.

    Fingertip pairs are drawn as for free contacts (``surface.sample(2 * count, rng)``
    with ``rng = numpy.random.default_rng(seed)``); a pair whose distance lies outside the
    hand's aperture range is redrawn from the same generator, so the starts depend on the
    seed alone. The palm is put on the far side of the fingertip line from the object's
    centroid (approach = centroid − midpoint, from above when the midpoint is the
    centroid), so a start does not begin with the palm inside a convex object.

    Raises:
        CommandError: EXIT_INPUT when too few pairs fit the aperture range (object too
            large or too small for the hand).
    """
    low, high = hand.aperture_range
    generator = np.random.default_rng(seed)
    starts: list[np.ndarray] = []
    drawn = 0
    while len(starts) < count:
        if drawn > MAX_START_REDRAWS * count:
            raise CommandError(
                f"only {len(starts)} of {drawn} random fingertip pairs on this object are {low:g}-{high:g} m apart "
                "(the gripper's aperture range); the object is too large or too small for the gripper",
                EXIT_INPUT,
            )
        wanted = count - len(starts)
        pairs = surface.sample(2 * wanted, rng=generator).reshape(wanted, 2, 3)
        drawn += wanted
        for first, second in pairs:
            if not low <= float(np.linalg.norm(second - first)) <= high:
                continue
            approach = surface.centroid - (first + second) / 2.0
            line = (second - first) / np.linalg.norm(second - first)
            if np.linalg.norm(approach - np.dot(approach, line) * line) < 1e-6 * surface.characteristic_length:
                approach = np.array([0.0, 0.0, -1.0])
            try:
                starts.append(hand.from_contacts(first, second, approach=approach))
            except InvalidInputError:
                continue  # approach parallel to the fingertip line: redraw
    return np.stack(starts)


def _check_solver(args: argparse.Namespace, hand: Any, stream: TextIO) -> str | None:
    """The QP backend name the run uses (None for free contacts, which pose no QP)."""
    from .solvers import available_solvers, backend_names, default_solver

    if args.solver is None:
        return None if hand is None else default_solver()

    if args.solver not in backend_names():
        choices = ", ".join(backend_names())
        raise CommandError(f"unknown --solver {args.solver!r}; choose one of: {choices} (see mesh-grasp solvers)", EXIT_USAGE)
    if args.solver not in available_solvers():
        raise CommandError(f"--solver {args.solver!r} is not installed here (see mesh-grasp solvers)", EXIT_SOLVER)
    if hand is None:
        if not args.quiet:
            print(f"mesh-grasp: note: --solver {args.solver} has no effect with --hand free (free contacts pose no QP)", file=stream)
        return None
    return args.solver


def _refine_trials(
    loaded: LoadedObject, starts: np.ndarray, args: argparse.Namespace, settings: Any, progress: Progress,
    hand: Any, solver: str | None,
) -> list[Any]:
    """Refine every start (free contacts: (B, k, 3) points; a hand: (B, n) configurations)."""
    from .refine import refine_batch

    results: list[Any] = []
    # A hand's steps are QPs solved grasp by grasp anyway: batches of one cost little and
    # let the progress bar move per trial.
    size = TRIAL_BATCH if hand is None else 1
    for first in range(0, starts.shape[0], size):
        batch = starts[first : first + size]
        if hand is None:
            results += refine_batch(loaded.surface, batch, args.law, max_steps=args.max_steps, tol=args.tol, closure=settings)
        else:
            from .step import refine_hand_batch

            refined = refine_hand_batch(loaded.surface, hand, batch, args.law, solver=solver, max_steps=args.max_steps, tol=args.tol)
            for result, scored in zip(refined, _score(loaded.surface, np.stack([r.contacts for r in refined]), np.stack([r.normals for r in refined]), settings)):
                result.closure, result.quality = scored.closure, scored.quality
            results += refined
        progress.advance(batch.shape[0])
    return results


#: Per-step records of the QP stepper summarized in "limits" and "solver", not copied to "details".
_PER_STEP_DETAILS = ("binding", "slack", "backend", "build_time", "solve_time", "check_time", "problems", "solver", "limits")


def _limits_record(details: dict[str, Any]) -> dict[str, Any] | None:
    """The report's "limits" of one hand run: binding limits, violated (softened) rows."""
    if "binding" not in details:
        return None
    per_step = details["binding"]
    counts: dict[str, int] = {}
    for names in per_step:
        for name in names:
            counts[name] = counts.get(name, 0) + 1
    violated = sorted({name for slack in details.get("slack", ()) for name, value in slack.items() if value > 0})
    return {
        "binding": list(per_step[-1]) if per_step else [],
        "binding_steps": counts,
        "collisions": violated,
        "max_slack": float(details.get("max_slack", 0.0)),
        "fingertip_distance": details.get("fingertip_distance"),
    }


def _solver_record(details: dict[str, Any]) -> dict[str, Any] | None:
    """The report's "solver" of one hand run: backend, solve count, fallbacks, times."""
    if "backend" not in details:
        return None
    backends = list(details["backend"])
    used = max(set(backends), key=backends.count) if backends else (details.get("solver") or [None])[0]
    return {
        "name": used,
        "solves": len(backends),
        "fallbacks": int(details.get("fell_back", 0)),
        "solve_time": float(np.sum(details.get("solve_time", ()))),
        "build_time": float(np.sum(details.get("build_time", ()))),
        "check_time": float(np.sum(details.get("check_time", ()))),
        "chain": list(details.get("solver") or ()),
    }


def _trial_record(index: int, result: Any, initial: Any, start_query: Any) -> dict[str, Any]:
    return {
        "index": index,
        "converged": bool(result.converged),
        "status": result.status,
        "steps": int(result.steps),
        "initial": _grasp_record(
            result.trajectory[0], start_query.contact, start_query.normal, result.history[0, 0], result.history[0, 1], initial
        ),
        "final": _grasp_record(result.points, result.contacts, result.normals, result.force_error, result.moment_error, result),
        "history": {"force_error": result.history[:, 0], "moment_error": result.history[:, 1]},
        "limits": _limits_record(result.details),
        "solver": _solver_record(result.details),
        "details": {key: value for key, value in result.details.items() if key not in _PER_STEP_DETAILS},
    }


def _summary(records: list[dict[str, Any]], wall_time: float) -> dict[str, Any]:
    epsilons = [record["final"]["quality"]["epsilon"] for record in records]
    closed = [record for record in records if record["final"]["closure"]["is_force_closure"]]
    best = max(closed, key=lambda record: record["final"]["quality"]["epsilon"]) if closed else None
    return {
        "trials": len(records),
        "converged": sum(record["converged"] for record in records),
        "force_closure_initial": sum(record["initial"]["closure"]["is_force_closure"] for record in records),
        "force_closure": len(closed),
        "median_steps": _median([record["steps"] for record in records]),
        "median_epsilon": _median(epsilons),
        "best_trial": None if best is None else best["index"],
        "best_epsilon": None if best is None else best["final"]["quality"]["epsilon"],
        "wall_time": wall_time,
    }


def _summary_line(summary: dict[str, Any], contact: str, mu: float) -> str:
    trials = summary["trials"]
    line = (
        f"{summary['converged']}/{trials} converged (median {summary['median_steps']:g} steps); "
        f"force closure ({contact}, mu={mu:g}): {summary['force_closure']}/{trials}, "
        f"{summary['force_closure_initial']}/{trials} at the start"
    )
    if summary["best_trial"] is not None:
        line += f"; best eps {_format_epsilon(summary['best_epsilon'])} (trial {summary['best_trial']})"
    return line + f"  [{summary['wall_time']:.2f} s]"


def _print_table(records: list[dict[str, Any]], hand: Any, out: TextIO) -> None:
    limits = hand is not None
    header = f"{'trial':>5}  {'converged':<9} {'steps':>6} {'|f|':>9} {'|m|/L':>9}  {'closure':<7} {'eps':>8}"
    if limits:
        header += "  binding limits"
    print(header, file=out)
    for record in records:
        final = record["final"]
        closure = "yes" if final["closure"]["is_force_closure"] else "no"
        line = (
            f"{record['index']:>5}  {'yes' if record['converged'] else 'no':<9} {record['steps']:>6} "
            f"{final['force_error']:9.2e} {final['moment_error']:9.2e}  {closure:<7} {_format_epsilon(final['quality']['epsilon']):>8}"
        )
        if limits:
            binding = (record["limits"] or {}).get("binding") or []
            # Row labels name the body and the obstacle piece ("collision:link1/object:p5:c3");
            # the table names the bodies, the report keeps the rows.
            bodies = list(dict.fromkeys(label.split("/")[0] for label in binding))
            line += "  " + (", ".join(bodies) if bodies else "-")
        print(line, file=out)


def _print_best_contacts(records: list[dict[str, Any]], summary: dict[str, Any], out: TextIO) -> None:
    """The final contacts (and normals) of the best force-closure trial: the grasp to use."""
    if summary["best_trial"] is None:
        return
    final = records[summary["best_trial"]]["final"]
    print(f"best grasp (trial {summary['best_trial']}), contact points and outward normals:", file=out)
    for point, normal in zip(final["contacts"], final["normals"]):
        coordinates = ", ".join(f"{value:+.4f}" for value in point)
        direction = ", ".join(f"{value:+.3f}" for value in normal)
        print(f"  p = ({coordinates}) m   n = ({direction})", file=out)


def _refine(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    hand = _make_hand(args)
    solver = _check_solver(args, hand, err)
    _check_output_paths(args.json, args.plot)
    object_text = args.object if args.object is not None else _default_object()
    loaded = load_object(object_text, args.finger_radius, err)
    surface = loaded.surface
    settings = _closure_settings(args)
    if not args.quiet:
        print(
            f"mesh-grasp refine {_object_line(loaded)}\n"
            f"law {args.law}, {'free contacts' if hand is None else hand.describe()} x{args.contacts}, "
            f"{args.trials} trial{'s' if args.trials != 1 else ''} (seed {args.seed}), tol {args.tol:g}, "
            f"at most {args.max_steps} steps",
            file=out,
        )
    began = time.perf_counter()
    try:
        if hand is None:
            starts = surface.sample(args.trials * args.contacts, rng=args.seed).reshape(args.trials, args.contacts, 3)
        else:
            starts = gripper_starts(surface, hand, args.trials, args.seed)
    except InvalidInputError as error:
        raise CommandError(str(error), EXIT_INPUT) from None
    progress = Progress(args.trials, err, _progress_enabled(args, err))
    try:
        results = _refine_trials(loaded, starts, args, settings, progress, hand, solver)
        start_queries = [surface.query(result.trajectory[0]) for result in results]
        initial = _score(
            surface, np.stack([q.contact for q in start_queries]), np.stack([q.normal for q in start_queries]), settings
        )
    finally:
        progress.close()
    wall_time = time.perf_counter() - began
    records = [_trial_record(i, result, initial[i], start_queries[i]) for i, result in enumerate(results)]
    summary = _summary(records, wall_time)
    if not args.quiet:
        _print_table(records, hand, out)
    print(_summary_line(summary, args.contact, args.mu), file=out)
    if not args.quiet:
        _print_best_contacts(records, summary, out)
    report = None
    if args.json is not None:
        from .refine import DEFAULT_MAX_MOVE, DEFAULT_STEP

        report = {
            **_header("refine", argv),
            "settings": {
                "law": args.law,
                "hand": args.hand,
                "contacts": args.contacts,
                "trials": args.trials,
                "seed": args.seed,
                "solver": solver,
                "tol": args.tol,
                "max_steps": args.max_steps,
                "step": DEFAULT_STEP,
                "max_move": DEFAULT_MAX_MOVE,
                "mu": args.mu,
                "contact_model": args.contact,
                "friction_edges": args.edges,
            },
            "object": loaded.info,
            "trials": records,
            "summary": summary,
        }

    def draw(path: Path) -> None:
        from .plots import plot_refinement

        title = (
            f"mesh-grasp refine, law {args.law}: {summary['converged']}/{summary['trials']} converged, "
            f"{summary['force_closure']}/{summary['trials']} force closure ({args.contact}, μ = {args.mu:g})"
        )
        label = loaded.info["argument"] if loaded.info["source"] != "analytic" else ""
        best = summary["best_trial"] if summary["best_trial"] is not None else 0
        plot_refinement(path, surface, results, tol=args.tol, title=title, label=label, hand=hand, hand_trial=best)

    _write_outputs(args.json, report, args.plot, draw)
    if not args.quiet:
        for label, path in (("report", args.json), ("figure", args.plot)):
            if path is not None:
                print(f"wrote {label} {path}", file=out)
        if args.plot is None and args.json is None and args.object is None:
            print("add --plot grasp.png to see the grasps, --json report.json to keep them", file=out)
    failed = [record for record in records if record["status"] == "solver_failed"]
    if failed:
        # The run itself is complete (its report says where each trial stopped), but a
        # step QP that no backend could solve is a solver failure: say so in the exit code.
        indices = ", ".join(str(record["index"]) for record in failed)
        message = failed[0]["details"].get("message") or "no backend solved a step QP"
        raise CommandError(f"solver failure: trial {indices} stopped: {message}", EXIT_SOLVER)
    return EXIT_OK


# --------------------------------------------------------------------------- check


def _parse_point(text: str, index: int) -> list[float]:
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


def _points_from_json(path: Path, trial: int | None) -> list[Any]:
    """Points from a JSON list, an object with "points" or "contacts", or a refine report."""
    import json

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CommandError(f"--points-json: file not found: {path}", EXIT_INPUT) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise CommandError(f"--points-json: cannot read {path} as JSON: {error}", EXIT_INPUT) from None
    if isinstance(data, dict) and data.get("command") == "refine" and isinstance(data.get("trials"), list):
        trials = data["trials"]
        if not trials:
            raise CommandError(f"--points-json: the report {path} has no trials", EXIT_INPUT)
        if trial is None:
            best = (data.get("summary") or {}).get("best_trial")
            trial = 0 if best is None else int(best)
        if not 0 <= trial < len(trials):
            raise CommandError(f"--trial {trial} is out of range: {path} has trials 0-{len(trials) - 1}", EXIT_INPUT)
        return trials[trial]["final"]["contacts"]
    if isinstance(data, dict):
        for key in ("contacts", "points"):
            if key in data:
                return data[key]
        raise CommandError(f"--points-json: {path} has neither 'points' nor 'contacts'", EXIT_INPUT)
    return data


def _given_points(args: argparse.Namespace) -> np.ndarray:
    if (args.points is None) == (args.points_json is None):
        raise CommandError("check needs exactly one of --points x,y,z ... or --points-json FILE", EXIT_USAGE)
    if args.points is not None:
        rows = [_parse_point(text, index) for index, text in enumerate(args.points)]
    else:
        rows = _points_from_json(args.points_json, args.trial)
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


#: check warns about given points farther than this (times L) from the surface.
FAR_FROM_SURFACE = 0.1


def _check(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    from .residuals import residuals_from_surface

    given = _given_points(args)
    _check_output_paths(args.json, args.plot)
    loaded = load_object(args.object, args.finger_radius, err)
    surface = loaded.surface
    query = surface.query(given)
    far = np.abs(query.distance) > FAR_FROM_SURFACE * surface.characteristic_length
    for index in np.flatnonzero(far):
        print(
            f"mesh-grasp: warning: point {index} is {abs(query.distance[index]):.3g} m from the fingertip-centre "
            f"surface (more than {FAR_FROM_SURFACE:g} L); it was projected onto the object",
            file=err,
        )
    settings = _closure_settings(args)
    scored = _score(surface, query.contact[None], query.normal[None], settings)[0]
    residuals = residuals_from_surface(query, 1, surface.characteristic_length)
    force_error, moment_error = float(residuals.force_error[0]), float(residuals.moment_error[0])
    grasp = _grasp_record(query.point, query.contact, query.normal, force_error, moment_error, scored)
    closure, quality = grasp["closure"], grasp["quality"]
    if not args.quiet:
        print(f"mesh-grasp check {_object_line(loaded)}", file=out)
        print(f"{'contact':>7}  {'given (m)':<29} {'moved (m)':>9}  {'contact on the object (m)':<29} normal", file=out)
        for index in range(given.shape[0]):
            row = lambda v: "(" + ", ".join(f"{x:+.4f}" for x in v) + ")"  # noqa: E731
            moved = float(np.linalg.norm(query.contact[index] - given[index]))
            print(f"{index:>7}  {row(given[index]):<29} {moved:9.2e}  {row(query.contact[index]):<29} {row(query.normal[index])}", file=out)
        print(f"|f| = {force_error:.3g}, |m|/L = {moment_error:.3g}", file=out)
    margin = "-inf" if closure["margin"] is None or not math.isfinite(closure["margin"]) else f"{closure['margin']:.3g}"
    print(
        f"force closure ({args.contact}, mu={args.mu:g}, {args.edges} edges): "
        f"{'yes' if closure['is_force_closure'] else 'no'} ({closure['status']}, rank {closure['rank']}, margin {margin}); "
        f"Ferrari-Canny eps = {_format_epsilon(quality['epsilon'])} ({quality['status']})",
        file=out,
    )
    report = None
    if args.json is not None:
        report = {
            **_header("check", argv),
            "settings": {"mu": args.mu, "contact_model": args.contact, "friction_edges": args.edges},
            "object": loaded.info,
            "given": given,
            "distance": query.distance,
            "grasp": grasp,
        }

    def draw(path: Path) -> None:
        from .plots import plot_grasp

        verdict = "force closure" if closure["is_force_closure"] else "not force closure"
        title = f"{verdict}, ε = {_format_epsilon(quality['epsilon'])} ({args.contact}, μ = {args.mu:g})"
        label = loaded.info["argument"] if loaded.info["source"] != "analytic" else ""
        plot_grasp(path, surface, query.contact, query.normal, given=given, mu=args.mu, title=title, label=label)

    _write_outputs(args.json, report, args.plot, draw)
    if not args.quiet:
        for label, path in (("report", args.json), ("figure", args.plot)):
            if path is not None:
                print(f"wrote {label} {path}", file=out)
    return EXIT_OK


# --------------------------------------------------------------------------- solvers


def _solvers(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    from .closure.backends import FALLBACK_ORDER as LP_ORDER
    from .closure.backends import closure_backends
    from .solvers import available_solvers, backend_names, default_solver
    from .solvers import registry

    qp_installed = available_solvers()
    lp_installed = closure_backends()
    qp_default = default_solver() if qp_installed else None
    lp_default = lp_installed[0] if lp_installed else None
    print("QP backends (the step QP; --solver NAME):", file=out)
    for name in backend_names():
        mark = "default" if name == qp_default else ("installed" if name in qp_installed else "missing")
        description = getattr(registry.spec(name), "description", "")
        print(f"  {name:<22} {mark:<9}  {description}", file=out)
    print("LP backends (the force-closure test; tried in this order until one passes the re-check):", file=out)
    for name in LP_ORDER:
        mark = "default" if name == lp_default else ("installed" if name in lp_installed else "missing")
        print(f"  {name:<22} {mark}", file=out)
    report = None
    if args.json is not None:
        report = {
            **_header("solvers", argv),
            "qp": {"installed": list(qp_installed), "default": qp_default},
            "lp": {"installed": list(lp_installed), "default": lp_default},
        }
        _check_output_paths(args.json)
    _write_outputs(args.json, report, None, None)
    return EXIT_OK


# --------------------------------------------------------------------------- bench


def _bench(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    from . import bench
    from .solvers import available_solvers, backend_names

    for name in args.backend or ():
        if name not in backend_names():
            raise CommandError(f"unknown --backend {name!r}; choose one of: {', '.join(backend_names())}", EXIT_USAGE)
        if name not in available_solvers():
            raise CommandError(f"--backend {name!r} is not installed here (see mesh-grasp solvers)", EXIT_SOLVER)
    _check_output_paths(args.json)
    accuracies = bench.ACCURACIES if args.accuracy == "both" else (args.accuracy,)
    started = time.perf_counter()
    result = bench.quick_bench(
        problems=args.problems, repeats=args.repeats, accuracies=accuracies,
        backends=list(dict.fromkeys(args.backend)) if args.backend else None,
        lp_grasps=args.lp_grasps, generate=args.generate, seed=args.seed,
    )
    wall = time.perf_counter() - started
    info = result.info
    default = next((r for r in reversed(result.qp) if r.backend == info["default_solver"]), None)  # high_accuracy last
    if default is None and result.qp:
        default = result.qp[0]
    clean = [r.backend for r in result.qp if r.passed == r.problems]
    summary = (
        f"{len(result.qp)} QP runs on {sum(v['problems'] for v in info['problem_sets'].values())} problems: "
        f"{len(clean)} with every answer passing the re-check"
    )
    if default is not None:
        summary += (f"; {default.backend} ({default.accuracy}) {default.passed}/{default.problems}, "
                    f"{default.build_solve_sgm * 1e6:.1f} us build+solve")
    if result.lp:
        lp_default = next((r for r in result.lp if r.backend == info["default_closure_backend"]), result.lp[0])
        summary += f"; LP {lp_default.backend} {lp_default.passed}/{lp_default.lps}, {lp_default.solve_sgm * 1e6:.1f} us"
    summary += f" ({wall:.1f} s)"
    if not args.quiet:
        sets = ", ".join(f"{name} {v['problems']}" for name, v in info["problem_sets"].items())
        print(f"mesh-grasp bench: {info['source_note']}; problems per set: {sets}; {info['repeats']} repeats", file=out)
        print("times: shifted geometric mean (shift 10 us) of per-problem medians; success: answers passing "
              "graspqp's re-check; slowdown: failures at 10 ms, 1.0 = best", file=out)
        print(bench.format_table(result.qp), file=out)
        if result.lp:
            print(file=out)
            print(bench.format_table(result.lp), file=out)
    print(summary, file=out)
    report = None
    if args.json is not None:
        report = {**_header("bench", argv), **result.to_dict(), "wall_time": wall}
    _write_outputs(args.json, report, None, None)
    if not args.quiet and args.json is not None:
        print(f"wrote report {args.json}", file=out)
    return EXIT_OK


# --------------------------------------------------------------------------- parser


def _epilog(examples: bool = False) -> str:
    codes = "\n".join(f"  {code:>3}  {meaning}" for code, meaning in EXIT_CODES.items())
    return (EXAMPLES + "\n" if examples else "") + f"exit codes:\n{codes}"


def _object_help() -> str:
    from .geometry.meshes import bundled_meshes

    names = ", ".join(bundled_meshes()) or "none installed"
    return (
        f"a mesh file (STL/OBJ/PLY/GLB), a bundled mesh name ({names}) or an analytic spec in metres: "
        "sphere:R, ellipsoid:A,B,C (semi-axes), box:X,Y,Z (side lengths), cylinder:R,H (axis z)"
    )


EXAMPLES = """examples:
  mesh-grasp refine                                   5 grasps on the towel roll
  mesh-grasp refine mustard_bottle --trials 20 --plot grasps.png --json grasps.json
  mesh-grasp refine ellipsoid:0.03,0.06,0.09 --finger-radius 0 --contacts 3 --law switching
  mesh-grasp check sphere:0.05 --points 0.06,0,0 -0.06,0,0 --contact hard
  mesh-grasp check mustard_bottle --points-json grasps.json --trial 3
  mesh-grasp solvers
  mesh-grasp bench --json bench.json                  quick solver comparison
"""


def _add_closure_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("force closure")
    group.add_argument("--mu", type=_nonnegative_float, default=DEFAULT_MU, help=f"friction coefficient (default {DEFAULT_MU})")
    group.add_argument(
        "--contact", choices=("soft", "hard"), default="soft",
        help="soft: with torsional friction (two-finger closure needs it); hard: point contact (default soft)",
    )
    group.add_argument("--edges", type=_cone_edges, default=8, help="friction-cone edges, at least 3 (default 8)")


def _add_common_options(parser: argparse.ArgumentParser, plot: bool = True) -> None:
    parser.add_argument(
        "--finger-radius", type=_nonnegative_float, default=DEFAULT_FINGER_RADIUS, metavar="RHO",
        help=f"fingertip radius rho in metres (default {DEFAULT_FINGER_RADIUS}; 0 for point contacts on a sphere or ellipsoid)",
    )
    parser.add_argument("--json", type=_output_path, metavar="PATH", help="write a JSON report (schema: docs/json_schema.md)")
    if plot:
        parser.add_argument("--plot", type=_output_path, metavar="PATH", help="write a PNG figure")
    parser.add_argument("--quiet", "-q", action="store_true", help="print only the summary line, no table, no progress bar")


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line (and the exit code of bad usage)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="mesh-grasp",
        description="Null-space grasp control (Platt, Fagg, Grupen 2010): refine grasps from local surface normals.",
        epilog=_epilog(examples=True),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="{refine,check,solvers,bench}")
    refine = commands.add_parser(
        "refine",
        help="refine grasps from random starts on an object",
        description="Refine grasps from random starts on OBJECT and score each by force closure and Ferrari-Canny eps.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    refine.add_argument(
        "object", nargs="?", metavar="OBJECT",
        help=_object_help() + f" (default {DEFAULT_OBJECT}, the paper's towel roll)",
    )
    refine.add_argument("--law", choices=LAWS, default="exact", help="control law (default exact: the paper's eq. 8)")
    refine.add_argument("--hand", choices=HANDS, default="free", help="free: free-floating contacts (default); gripper: two-finger gripper")
    refine.add_argument("--contacts", type=int, choices=(2, 3), default=2, help="contacts per grasp (default 2)")
    refine.add_argument("--trials", type=_positive_int, default=DEFAULT_TRIALS, help=f"random starts (default {DEFAULT_TRIALS})")
    refine.add_argument("--seed", type=_nonnegative_int, default=0, help="seed of the random starts (default 0)")
    refine.add_argument("--solver", metavar="NAME", help="QP backend of the step QP (see mesh-grasp solvers; default: the fastest installed)")
    refine.add_argument("--max-steps", type=_nonnegative_int, default=2000, help="iteration budget per trial (default 2000)")
    refine.add_argument("--tol", type=_positive_float, default=1e-4, help="converged when |f| <= tol and |m|/L <= tol (default 1e-4)")
    _add_common_options(refine)
    _add_closure_options(refine)
    refine.set_defaults(handler=_refine)

    check = commands.add_parser(
        "check",
        help="force closure and eps of given contacts",
        description="Project the given points onto OBJECT and report force closure (verdict, margin, rank) and Ferrari-Canny eps.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    check.add_argument("object", metavar="OBJECT", help=_object_help())
    check.add_argument(
        "--points", nargs="+", action="extend", metavar="X,Y,Z",
        help="contact points in metres, at least two (negative coordinates are fine: --points 0.06,0,0 -0.06,0,0)",
    )
    check.add_argument(
        "--points-json", type=Path, metavar="FILE",
        help='contacts from JSON: a list of [x, y, z], {"points": [...]}, or a mesh-grasp refine report (its best trial)',
    )
    check.add_argument("--trial", type=_nonnegative_int, help="with a refine report: take this trial's final contacts")
    _add_common_options(check)
    _add_closure_options(check)
    check.set_defaults(handler=_check)

    solvers = commands.add_parser(
        "solvers",
        help="the QP and LP backends installed here",
        description="List the QP backends (step QP) and LP backends (force-closure test) and the default of each.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    solvers.add_argument("--json", type=_output_path, metavar="PATH", help="write the list as JSON")
    solvers.set_defaults(handler=_solvers)

    bench = commands.add_parser(
        "bench",
        help="quick solver comparison on recorded step QPs and closure LPs",
        description=(
            "Solve a few recorded step QPs (Experiment 1, towel roll, bottles: benchmarks/data) with every installed "
            "QP backend, and closure LPs with every LP backend; an answer counts as a success only if it passes "
            "graspqp's own re-check. Times are shifted geometric means (shift 10 us). Without the repository's "
            "benchmarks/data the problem sets are generated on the fly (the output says so). The full report: "
            "python benchmarks/solvers.py."
        ),
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bench.add_argument("--problems", type=_positive_int, default=10, metavar="N", help="problems per problem set (default 10)")
    bench.add_argument("--repeats", type=_positive_int, default=3, help="timing passes; per problem the median (default 3)")
    bench.add_argument(
        "--accuracy", choices=("high_accuracy", "default", "both"), default="high_accuracy",
        help="high_accuracy: graspqp's solver settings (default); default: each solver's own tolerances; both",
    )
    bench.add_argument(
        "--backend", action="append", metavar="NAME",
        help="QP backend to compare (repeat for several; default: every installed one, see mesh-grasp solvers)",
    )
    bench.add_argument("--lp-grasps", type=_nonnegative_int, default=20, metavar="N",
                       help="random grasps per contact count for the LP comparison (default 20; 0: no LPs)")
    bench.add_argument("--generate", action="store_true", help="generate the problem sets on the fly even if recorded ones exist")
    bench.add_argument("--seed", type=_nonnegative_int, default=0, help="seed of generated problems and random grasps (default 0)")
    bench.add_argument("--json", type=_output_path, metavar="PATH", help="write the comparison as JSON")
    bench.add_argument("--quiet", "-q", action="store_true", help="print only the summary line")
    bench.set_defaults(handler=_bench)
    return parser


# --------------------------------------------------------------------------- main


def _attach_point_values(argv: Sequence[str]) -> list[str]:
    """``--points 1,0,0 -1,0,0`` as ``--points=1,0,0 --points=-1,0,0``.

    argparse takes "-1,0,0" for an option (it only knows plain negative numbers), so every
    comma-separated token after ``--points`` is attached to its own ``--points=``.
    """
    rewritten: list[str] = []
    index = 0
    while index < len(argv):
        token = argv[index]
        index += 1
        if token != "--points":
            rewritten.append(token)
            continue
        values = []
        while index < len(argv) and "," in argv[index] and not argv[index].startswith("--"):
            values.append(argv[index])
            index += 1
        # With no values attached, keep the bare option so argparse says what is missing.
        rewritten += [f"--points={value}" for value in values] if values else [token]
    return rewritten


def main(argv: Sequence[str] | None = None, *, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Run ``mesh-grasp`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(_attach_point_values(argv))
    except SystemExit as exit_:  # argparse: --help (0) or a usage error (2, message already printed)
        return int(exit_.code or 0)
    try:
        return args.handler(args, argv, out, err)
    except CommandError as error:
        message, code = str(error), error.code
    except (NoSolutionFound, SolverNotAvailable) as error:
        message, code = f"solver failure: {error}", EXIT_SOLVER
    except MeshError as error:
        message, code = str(error), EXIT_INPUT
    except GraspQPError as error:
        message, code = str(error), EXIT_INPUT
    except KeyboardInterrupt:
        message, code = "interrupted", EXIT_INTERRUPTED
    except Exception as error:  # a bug: one line, unless asked for the traceback
        if os.environ.get("MESH_GRASP_TRACEBACK"):
            raise
        message, code = f"internal error: {type(error).__name__}: {error} (a bug; MESH_GRASP_TRACEBACK=1 shows where)", EXIT_INTERNAL
    print(f"mesh-grasp: error: {' '.join(message.split())}", file=err)
    return code


if __name__ == "__main__":
    sys.exit(main())
