"""``mesh-grasp refine [OBJECT]``: refine grasps from random starts and score each one.

Per trial it prints whether the trial converged, its steps, final residuals, force-closure
verdict and ε; then the summary (converged and non-converged trials counted apart) and the
best grasp: the converged force-closure trial of largest ε, or a line saying there is none.
``--json`` and ``--plot`` write a report and a figure. With ``--validate`` every final grasp
is also simulated in MuJoCo (:mod:`graspqp.app.validation`, the code path of ``mesh-grasp
validate``): a "holds" column, ``trials[].validation`` and ``validation`` in the report.
Trials whose hand stopped at a step QP no backend solved still get their complete report,
then the command exits with EXIT_SOLVER.

With ``--hand gripper`` a table sits at the object's lowest point (``--table-height Z``
moves it, ``--no-table`` drops it): the starts are collision-free with the object and the
table, from every side above it (:func:`graspqp.refinement.starts.clear_gripper_starts`),
and the table is one of the limits (:func:`graspqp.limits.default_limits`), so no hand
body goes below it.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, Callable, Sequence, TextIO

import numpy as np

from ...errors import InvalidInputError
from ..backends import check_backend
from ..exits import EXIT_INPUT, EXIT_OK, EXIT_SOLVER, EXIT_USAGE, CommandError
from ..loading import LoadedObject, default_object, load_object
from ..outputs import check_output_paths, print_written, write_outputs
from ..progress import Progress, progress_enabled
from ..records import closure_settings, failed_trials, report_header, summary_record, trial_record
from ..tables import object_line, print_best_contacts, print_trial_table, summary_line, validation_line

__all__ = ["TRIAL_BATCH", "make_hand", "check_solver", "check_table_options", "table_of", "refine_trials", "run"]

#: Free-contact trials are refined in batches of this size (one vectorized loop each);
#: fixed, so the results do not depend on whether a progress bar is shown.
TRIAL_BATCH = 10


def make_hand(args: argparse.Namespace) -> Any:
    """None for free contacts, else the hand of ``--hand`` (:func:`graspqp.app.hand_loading.load_hand`)."""
    from ..hand_loading import load_hand

    return load_hand(args)


def check_table_options(args: argparse.Namespace) -> None:
    """``--table-height`` and ``--no-table`` are gripper options: free contacts have no body to keep above a table."""
    if args.hand == "free" and (args.table_height is not None or args.no_table):
        option = "--no-table" if args.no_table else "--table-height"
        raise CommandError(f"{option} needs --hand gripper (free contacts have no hand body to keep above a table)", EXIT_USAGE)


def table_of(args: argparse.Namespace, surface: Any, hand: Any) -> tuple[float | None, str]:
    """(table height in metres or None, where it came from: "object_base", "given" or "none")."""
    from ...refinement.starts import object_base_height

    if hand is None or args.no_table:
        return None, "none"
    if args.table_height is not None:
        return float(args.table_height), "given"
    return object_base_height(surface), "object_base"


def check_solver(args: argparse.Namespace, hand: Any, stream: TextIO) -> str | None:
    """The QP backend name the run uses (None for free contacts, which pose no QP)."""
    from ...solvers import default_solver

    if args.solver is None:
        return None if hand is None else default_solver()
    check_backend(args.solver, "--solver")
    if hand is None:
        if not args.quiet:
            print(f"mesh-grasp: note: --solver {args.solver} has no effect with --hand free (free contacts pose no QP)", file=stream)
        return None
    return args.solver


def refine_trials(
    loaded: LoadedObject, starts: np.ndarray, args: argparse.Namespace, settings: Any, progress: Progress,
    hand: Any, solver: str | None, table_height: float | None = None,
) -> list[Any]:
    """Refine every start (free contacts: (B, k, 3) points; a hand: (B, n) configurations under
    :func:`graspqp.limits.default_limits`, with the table at ``table_height`` if given)."""
    from ...limits import default_limits
    from ...refinement import refine_batch, refine_hand_with_restarts

    limits = None if hand is None else default_limits(hand, loaded.surface, table_height=table_height)
    run = dict(hand=hand, limits=limits, solver=solver, max_steps=args.max_steps, tol=args.tol, closure=settings)
    restarts = trial_restarts(args, hand)
    results: list[Any] = []
    # A hand's steps are QPs solved grasp by grasp anyway: batches of one cost little and
    # let the progress bar move per trial.
    size = TRIAL_BATCH if hand is None else 1
    for first in range(0, starts.shape[0], size):
        batch = starts[first : first + size]
        if restarts:
            # Each trial its own restart seed, so a trial's result does not depend on the others.
            results += refine_hand_with_restarts(loaded.surface, batch, args.law, table_height=table_height,
                                                 restarts=restarts, seed=restart_seed(args.seed, first), **run)
        else:
            results += refine_batch(loaded.surface, batch, args.law, restarts=0, **run)
        progress.advance(batch.shape[0])
    return results


def trial_restarts(args: argparse.Namespace, hand: Any) -> int:
    """--restarts for the gripper (the restarts place it at antipodal pairs; the hands from models
    are not restarted yet, as in datasets), else 0."""
    from ...hands import TwoFingerGripper

    return args.restarts if isinstance(hand, TwoFingerGripper) else 0


def restart_seed(seed: int, trial: int) -> int:
    """The restart pool's seed of trial ``trial`` of a run seeded ``seed`` (0 … 2⁶²)."""
    return int(np.random.SeedSequence([seed, trial]).generate_state(1, np.uint64)[0]) >> 2


def _random_starts(surface: Any, hand: Any, args: argparse.Namespace, table_height: float | None) -> np.ndarray:
    """(trials, contacts, 3) fingertip centres, or (trials, n) collision-free gripper configurations, from --seed."""
    from ...refinement.starts import free_contact_starts

    try:
        if hand is None:
            return free_contact_starts(surface, args.trials, args.contacts, args.seed)
        from ...refinement.model_starts import hand_starts

        return hand_starts(surface, hand, args.trials, args.seed, table_height=table_height)
    except InvalidInputError as error:
        raise CommandError(str(error), EXIT_INPUT) from None


def _settings_record(args: argparse.Namespace, solver: str | None, table: tuple[float | None, str],
                     restarts: int) -> dict[str, Any]:
    """The report's "settings" of the run."""
    from ...refinement import DEFAULT_MAX_MOVE, DEFAULT_STEP

    return {
        "law": args.law,
        "hand": args.hand,
        "contacts": args.contacts,
        "trials": args.trials,
        "seed": args.seed,
        "solver": solver,
        "tol": args.tol,
        "max_steps": args.max_steps,
        "restarts": restarts,
        "step": DEFAULT_STEP,
        "max_move": DEFAULT_MAX_MOVE,
        "mu": args.mu,
        "contact_model": args.contact,
        "friction_edges": args.edges,
        "table_height": table[0],
        "table": table[1],
    }


def _figure(args: argparse.Namespace, loaded: LoadedObject, results: list[Any], summary: dict[str, Any], hand: Any) -> Callable[[Path], None]:
    """What ``--plot`` draws: residuals and the 3-D view, the hand of the best trial."""

    def draw(path: Path) -> None:
        from ..plots import plot_refinement

        title = (
            f"mesh-grasp refine, law {args.law}: {summary['converged']}/{summary['trials']} converged, "
            f"{summary['force_closure']}/{summary['trials']} force closure ({args.contact}, μ = {args.mu:g})"
        )
        label = loaded.info["argument"] if loaded.info["source"] != "analytic" else ""
        best = summary["best_trial"] if summary["best_trial"] is not None else 0
        plot_refinement(path, loaded.surface, results, tol=args.tol, title=title, label=label, hand=hand, hand_trial=best)

    return draw


def _print_intro(args: argparse.Namespace, loaded: LoadedObject, hand: Any, table: tuple[float | None, str], out: TextIO) -> None:
    print(
        f"mesh-grasp refine {object_line(loaded)}\n"
        f"law {args.law}, {'free contacts' if hand is None else hand.describe()} x{args.contacts}, "
        f"{args.trials} trial{'s' if args.trials != 1 else ''} (seed {args.seed}), tol {args.tol:g}, "
        f"at most {args.max_steps} steps",
        file=out,
    )
    if hand is not None:
        height, source = table
        where = {"object_base": " (the object's lowest point)", "given": " (--table-height)"}
        print("no table (--no-table)" if height is None else f"table at z = {height:.4g} m{where[source]}", file=out)


def _run_trials(
    args: argparse.Namespace, loaded: LoadedObject, hand: Any, solver: str | None, table_height: float | None, err: TextIO,
) -> tuple[list[Any], list[dict[str, Any]], float]:
    """Refine and score every trial: (results, trial records, wall time of refining and scoring)."""
    from ...refinement.closure import grasp_closure

    surface = loaded.surface
    settings = closure_settings(args)
    began = time.perf_counter()
    starts = _random_starts(surface, hand, args, table_height)
    progress = Progress(args.trials, err, progress_enabled(args, err))
    try:
        results = refine_trials(loaded, starts, args, settings, progress, hand, solver, table_height)
        start_queries = [surface.query(result.trajectory[0]) for result in results]
        verdicts, qualities = grasp_closure(
            surface, np.stack([q.contact for q in start_queries]), np.stack([q.normal for q in start_queries]), settings
        )
    finally:
        progress.close()
    wall_time = time.perf_counter() - began
    records = [trial_record(i, result, (verdicts[i], qualities[i]), start_queries[i]) for i, result in enumerate(results)]
    return results, records, wall_time


def _validate(args: argparse.Namespace, loaded: LoadedObject, hand: Any, records: list[dict[str, Any]], err: TextIO) -> dict[str, Any]:
    """``--validate``: each trial record gets its ``validation``; returns the report's ``validation`` section."""
    from ..validation import validate_trials, validation_options

    validations, section = validate_trials(loaded.surface, hand, records, validation_options(args), err,
                                           progress_enabled(args, err))
    for record, validation in zip(records, validations):
        record["validation"] = validation
    return section


def run(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    """``mesh-grasp refine``: see the module docstring."""
    check_table_options(args)
    hand = make_hand(args)
    if args.validate and args.hand not in ("free", "gripper"):
        raise CommandError(f"--validate simulates free contacts and the gripper; not --hand {args.hand}", EXIT_USAGE)
    solver = check_solver(args, hand, err)
    check_output_paths(args.json, args.plot, inputs=(args.object,))
    if args.validate:
        from ..validation import check_physics_available

        check_physics_available()  # before refining: a missing extra should not cost the run
    loaded = load_object(args.object if args.object is not None else default_object(), args.finger_radius, err)
    table = table_of(args, loaded.surface, hand)
    if not args.quiet:
        _print_intro(args, loaded, hand, table, out)
    results, records, wall_time = _run_trials(args, loaded, hand, solver, table[0], err)
    summary = summary_record(records, wall_time)
    validation = _validate(args, loaded, hand, records, err) if args.validate else None
    if not args.quiet:
        print_trial_table(records, hand, out)
    print(summary_line(summary, args.contact, args.mu), file=out)
    if validation is not None:
        print(validation_line(validation), file=out)
    if not args.quiet:
        print_best_contacts(records, summary, out)
    report = None
    if args.json is not None:
        report = {
            **report_header("refine", argv),
            "settings": _settings_record(args, solver, table, trial_restarts(args, hand)),
            "object": loaded.info,
            "trials": records,
            "summary": summary,
        }
        if validation is not None:
            report["validation"] = validation
    write_outputs(args.json, report, args.plot, _figure(args, loaded, results, summary, hand))
    if not args.quiet:
        print_written(out, args.json, args.plot)
        if args.plot is None and args.json is None and args.object is None:
            print("add --plot grasp.png to see the grasps, --json report.json to keep them", file=out)
    failed = failed_trials(records)
    if failed is not None:
        # The run itself is complete (its report says where each trial stopped), but a
        # step QP that no backend could solve is a solver failure: say so in the exit code.
        indices, message = failed
        raise CommandError(f"solver failure: trial {', '.join(map(str, indices))} stopped: {message}", EXIT_SOLVER)
    return EXIT_OK
