"""The ``mesh-grasp`` command line: the parser and :func:`main`.

``mesh-grasp refine [OBJECT]``
    Refine grasps from random starts on OBJECT and print, per trial, whether it converged,
    its steps, final residuals, force-closure verdict and ε; ``--json`` and ``--plot``
    write a report and a figure (:mod:`graspqp.app.commands.refine`).
``mesh-grasp check OBJECT --points x,y,z x,y,z ...``
    Project given contacts onto OBJECT and report force closure and ε
    (:mod:`graspqp.app.commands.check`).
``mesh-grasp solvers``
    The QP and LP backends installed here and the default of each.
``mesh-grasp bench``
    A quick solver comparison: a few recorded step QPs and closure LPs solved by every
    installed backend, re-checked and timed (:mod:`graspqp.bench`; the full report is
    ``benchmarks/solvers.py``).
``mesh-grasp validate REPORT.json``
    Simulate each trial's final grasp of a refine report in MuJoCo (the physics extra) and
    write a new report with the physical verdicts (:mod:`graspqp.app.commands.validate`);
    ``refine --validate`` does the same right after refining.

OBJECT is a mesh file (STL/OBJ/PLY/GLB), a bundled mesh name (``towel_roll``) or an
analytic spec (``sphere:R``, ``ellipsoid:a,b,c``, ``box:x,y,z``, ``cylinder:R,H``, metres).

Errors end the command with one line on stderr and the exit code of :data:`EXIT_CODES`
(never a traceback, except for a bug: set ``MESH_GRASP_TRACEBACK=1`` to see it). Output
files are written atomically, together, at the end: a failed run leaves none behind.

Start-up is kept short (a grasp command should answer in about a second): this module and
the parser import only the standard library and graspqp's light modules (the option bounds of
:mod:`graspqp.ranges`, :mod:`graspqp.closure.defaults`, the bundled mesh names), so ``--help``
and usage errors load no numpy, scipy or trimesh (``tests/app/test_cold_start.py``); numpy,
trimesh, matplotlib, tqdm, the closure LP and QP backends are imported by the commands that
need them, and cvxpy, qpsolvers and MuJoCo never at start.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path
from typing import Any, Callable, Sequence, TextIO

from ..closure.defaults import DEFAULT_CONTACT, DEFAULT_EDGES, DEFAULT_MU
from .exits import EXIT_BROKEN_PIPE, EXIT_CODES, EXIT_INTERNAL, EXIT_USAGE, CommandError, exit_for
from .hand_parser import add_hand_options
from .interrupts import handle_signals, raise_if_signalled, received_interruption
from .loading import DEFAULT_OBJECT
from .options import (
    BENCH_MAX_LP_GRASPS, BENCH_MAX_PROBLEMS, BENCH_MAX_REPEATS, COUNT, FINGER_RADIUS, FRICTION, HEIGHT, MASS, MAX_STEPS_OPTION,
    NOISE_DEGREES, NOISE_MM, NOISE_SAMPLES, RESTARTS, SEED, TOLERANCE, TRIAL_INDEX, cone_edges, integer_in, output_path, trial_indices,
)

__all__ = ["COMMANDS", "EXIT_CODES", "CommandError", "build_parser", "command_runner", "attach_point_values", "main"]

LAWS = ("exact", "approximate", "switching", "force", "moment")
DEFAULT_FINGER_RADIUS = 0.01
DEFAULT_TRIALS = 5
#: The subcommands, each run by ``graspqp.app.commands.<name>.run`` (imported only when it runs).
COMMANDS = ("refine", "check", "solvers", "bench", "dataset", "validate", "hand")
#: graspqp.physics.PRESETS by name (spelled out: the parser does not import the physics package).
PRESET_NAMES = ("graspqp", "dexgraspbench")
#: graspqp.physics.PoseNoise's defaults, in the options' units (mm, degrees).
DEFAULT_NOISE_MM = 2.0
DEFAULT_NOISE_DEG = 2.0
#: graspqp.refinement.hand_escapes.DEFAULT_HAND_RESTARTS (spelled out for the same reason).
DEFAULT_HAND_RESTARTS = 3

EXAMPLES = """examples:
  mesh-grasp refine                                   5 grasps on the towel roll
  mesh-grasp refine mustard_bottle --trials 20 --plot grasps.png --json grasps.json
  mesh-grasp refine ellipsoid:0.03,0.06,0.09 --finger-radius 0 --contacts 3 --law switching
  mesh-grasp check sphere:0.05 --points 0.06,0,0 -0.06,0,0 --contact hard
  mesh-grasp check mustard_bottle --points-json grasps.json --trial 3
  mesh-grasp solvers
  mesh-grasp bench --json bench.json                  quick solver comparison
  mesh-grasp refine sphere:0.05 --validate            does each grasp hold in MuJoCo?
  mesh-grasp validate grasps.json --out held.json --noise-samples 10
"""


# --------------------------------------------------------------------------- parser


def _epilog(examples: bool = False) -> str:
    codes = "\n".join(f"  {code:>3}  {meaning}" for code, meaning in EXIT_CODES.items())
    return (EXAMPLES + "\n" if examples else "") + f"exit codes:\n{codes}"


def _object_help() -> str:
    from ..geometry.bundled import bundled_meshes  # the names only: no numpy for --help

    names = ", ".join(bundled_meshes()) or "none installed"
    return (
        f"a mesh file (STL/OBJ/PLY/GLB), a bundled mesh name ({names}) or an analytic spec in metres: "
        "sphere:R, ellipsoid:A,B,C (semi-axes), box:X,Y,Z (side lengths), cylinder:R,H (axis z)"
    )


def _add_closure_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("force closure")
    group.add_argument("--mu", type=FRICTION, default=DEFAULT_MU, help=f"friction coefficient (default {DEFAULT_MU})")
    group.add_argument(
        "--contact", choices=("soft", "hard"), default=DEFAULT_CONTACT,
        help=f"soft: with torsional friction (two-finger closure needs it); hard: point contact (default {DEFAULT_CONTACT})",
    )
    group.add_argument("--edges", type=cone_edges, default=DEFAULT_EDGES,
                       help=f"friction-cone edges, at least 3 (default {DEFAULT_EDGES})")


def _add_common_options(parser: argparse.ArgumentParser, plot: bool = True) -> None:
    parser.add_argument(
        "--finger-radius", type=FINGER_RADIUS, default=DEFAULT_FINGER_RADIUS, metavar="RHO",
        help=f"fingertip radius rho in metres (default {DEFAULT_FINGER_RADIUS}; 0 for point contacts on a sphere or ellipsoid)",
    )
    parser.add_argument("--json", type=output_path, metavar="PATH", help="write a JSON report (schema: docs/json_schema.md)")
    if plot:
        parser.add_argument("--plot", type=output_path, metavar="PATH", help="write a PNG figure")
    parser.add_argument("--quiet", "-q", action="store_true", help="print only the summary line, no table, no progress bar")


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line (and the exit code of bad usage)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _add_command(commands: Any, name: str, summary: str, description: str) -> argparse.ArgumentParser:
    """A subcommand: ``summary`` in the command list, ``description`` atop its own --help."""
    return commands.add_parser(
        name, help=summary, description=description, epilog=_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter
    )


def _add_refine(commands: Any) -> None:
    refine = _add_command(
        commands, "refine", "refine grasps from random starts on an object",
        "Refine grasps from random starts on OBJECT and score each by force closure and Ferrari-Canny eps.",
    )
    refine.add_argument(
        "object", nargs="?", metavar="OBJECT",
        help=_object_help() + f" (default {DEFAULT_OBJECT}, the paper's towel roll)",
    )
    refine.add_argument("--law", choices=LAWS, default="exact", help="control law (default exact: the paper's eq. 8)")
    add_hand_options(refine)
    refine.add_argument("--contacts", type=int, choices=(2, 3), default=2,
                        help="contacts per grasp (default 2; with --hand MODEL, as many as --fingertips)")
    refine.add_argument("--trials", type=COUNT, default=DEFAULT_TRIALS, help=f"random starts (default {DEFAULT_TRIALS})")
    refine.add_argument("--seed", type=SEED, default=0, help="seed of the random starts (default 0)")
    refine.add_argument("--solver", metavar="NAME", help="QP backend of the step QP (see mesh-grasp solvers; default: the fastest installed)")
    refine.add_argument("--max-steps", type=MAX_STEPS_OPTION, default=2000, help="iteration budget per trial (default 2000)")
    refine.add_argument("--tol", type=TOLERANCE, default=1e-4, help="converged when |f| <= tol and |m|/L <= tol (default 1e-4)")
    refine.add_argument("--restarts", type=RESTARTS, default=DEFAULT_HAND_RESTARTS, metavar="N",
                        help="--hand gripper: a trial held by a limit or stalled without progress after 500 steps is "
                             f"re-placed at a reachable antipodal pair, at most N times within --max-steps "
                             f"(default {DEFAULT_HAND_RESTARTS}; 0: never)")
    _add_table_options(refine)
    _add_common_options(refine)
    _add_closure_options(refine)
    physics = refine.add_argument_group("physics validation (pip install graspqp[physics])")
    physics.add_argument("--validate", action="store_true",
                         help="simulate every final grasp in MuJoCo: a holds column, and the records in --json")
    _add_protocol_options(physics)


def _add_protocol_options(group: Any) -> None:
    group.add_argument("--preset", choices=PRESET_NAMES, default=PRESET_NAMES[0],
                       help="validation protocol: graspqp's (default) or DexGraspBench's settings (docs/physics.md)")
    group.add_argument("--mass", type=MASS, metavar="KG",
                       help="the object's mass in kg (default: the preset's, 0.1; forces scale with it)")


def _add_table_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group(
        "table (--hand gripper only)",
        "The gripper works above a table, by default at the object's lowest point: it starts clear of the object "
        "and the table, from every side above the table, and no hand body may go below the table while it moves.",
    )
    table = group.add_mutually_exclusive_group()
    table.add_argument("--table-height", type=HEIGHT, metavar="Z",
                       help="z of the table in metres, in the object's frame (default: the object's lowest point)")
    table.add_argument("--no-table", action="store_true", help="no table: the gripper may start from any side and go anywhere clear of the object")


def _add_check(commands: Any) -> None:
    check = _add_command(
        commands, "check", "force closure and eps of given contacts",
        "Project the given points onto OBJECT and report force closure (verdict, margin, rank) and Ferrari-Canny eps.",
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
    check.add_argument("--trial", type=TRIAL_INDEX, help="with a refine report: take this trial's final contacts")
    _add_common_options(check)
    _add_closure_options(check)


def _add_solvers(commands: Any) -> None:
    solvers = _add_command(
        commands, "solvers", "the QP and LP backends installed here",
        "List the QP backends (step QP) and LP backends (force-closure test) and the default of each.",
    )
    solvers.add_argument("--json", type=output_path, metavar="PATH", help="write the list as JSON")


def _add_bench(commands: Any) -> None:
    bench = _add_command(
        commands, "bench", "quick solver comparison on recorded step QPs and closure LPs",
        "Solve a few recorded step QPs (Experiment 1, towel roll, bottles: benchmarks/data) with every installed "
        "QP backend, and closure LPs with every LP backend; an answer counts as a success only if it passes "
        "graspqp's own re-check. Times are shifted geometric means (shift 10 us). Without the repository's "
        "benchmarks/data the problem sets are generated on the fly (the output says so). The full report: "
        "python benchmarks/solvers.py.",
    )
    bench.add_argument("--problems", type=integer_in(1, BENCH_MAX_PROBLEMS), default=10, metavar="N", help="problems per problem set (default 10)")
    bench.add_argument("--repeats", type=integer_in(1, BENCH_MAX_REPEATS), default=3, help="timing passes; per problem the median (default 3)")
    bench.add_argument(
        "--accuracy", choices=("high_accuracy", "default", "both"), default="high_accuracy",
        help="high_accuracy: graspqp's solver settings (default); default: each solver's own tolerances; both",
    )
    bench.add_argument(
        "--backend", action="append", metavar="NAME",
        help="QP backend to compare (repeat for several; default: every installed one, see mesh-grasp solvers)",
    )
    bench.add_argument("--lp-grasps", type=integer_in(0, BENCH_MAX_LP_GRASPS), default=20, metavar="N",
                       help="random grasps per contact count for the LP comparison (default 20; 0: no LPs)")
    bench.add_argument("--generate", action="store_true", help="generate the problem sets on the fly even if recorded ones exist")
    bench.add_argument("--seed", type=SEED, default=0, help="seed of generated problems and random grasps (default 0)")
    bench.add_argument("--json", type=output_path, metavar="PATH", help="write the comparison as JSON")
    bench.add_argument("--quiet", "-q", action="store_true", help="print only the summary line")


def _add_validate(commands: Any) -> None:
    validate = _add_command(
        commands, "validate", "does each grasp of a refine report hold in MuJoCo?",
        "Read a mesh-grasp refine --json report, rebuild its object, simulate every trial's final grasp in MuJoCo "
        "(squeeze, settle, then one force or torque at a time; docs/physics.md) and write a new report with each "
        "trial's verdict and the hold rates. Needs the physics extra: pip install graspqp[physics].",
    )
    validate.add_argument("report", type=Path, metavar="REPORT.json", help="a mesh-grasp refine --json report")
    validate.add_argument("--out", type=output_path, metavar="NEW.json", help="write the validation report (schema: docs/json_schema.md)")
    validate.add_argument("--trials", type=trial_indices, metavar="I,J,...", help="validate only these trials (default: all)")
    _add_protocol_options(validate)
    noise = validate.add_argument_group("pose noise (a success probability per grasp)")
    noise.add_argument("--noise-samples", type=NOISE_SAMPLES, metavar="N", help="replays per grasp with the object's pose perturbed (default: none)")
    noise.add_argument("--noise-mm", type=NOISE_MM, default=DEFAULT_NOISE_MM, metavar="A",
                       help=f"translation noise: each coordinate uniform in [-A, A] mm (default {DEFAULT_NOISE_MM:g})")
    noise.add_argument("--noise-deg", type=NOISE_DEGREES, default=DEFAULT_NOISE_DEG, metavar="B",
                       help=f"rotation noise: angle uniform in [-B, B] degrees about a random axis (default {DEFAULT_NOISE_DEG:g})")
    noise.add_argument("--seed", type=SEED, default=0, help="seed of the pose noise (default 0)")
    validate.add_argument("--quiet", "-q", action="store_true", help="print only the summary line, no table, no progress bar")


def build_parser() -> argparse.ArgumentParser:
    """The ``mesh-grasp`` parser: one subcommand per :data:`COMMANDS` entry (its name in ``command``)."""
    parser = _Parser(
        prog="mesh-grasp",
        description="Null-space grasp control (Platt, Fagg, Grupen 2010): refine grasps from local surface normals.",
        epilog=_epilog(examples=True),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="{" + ",".join(COMMANDS) + "}")
    _add_refine(commands)
    _add_check(commands)
    _add_solvers(commands)
    _add_bench(commands)
    from .dataset_parser import add_dataset_parser  # argparse only: pyarrow and ray load when it runs

    add_dataset_parser(commands)
    _add_validate(commands)
    from .hand_parser import add_hand_parser

    add_hand_parser(commands)
    return parser


# --------------------------------------------------------------------------- main


def command_runner(command: str) -> Callable[[argparse.Namespace, Sequence[str], TextIO, TextIO], int]:
    """``run(args, argv, out, err)`` of a subcommand, imported now (so --help and usage errors do not pay for it)."""
    return importlib.import_module(f".commands.{command}", __package__).run


def attach_point_values(argv: Sequence[str]) -> list[str]:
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


def _quiet_broken_pipe(out: TextIO) -> int:
    """stdout was closed early (``| head``): point it at /dev/null so the exit flush is silent."""
    if out is sys.stdout:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    return EXIT_BROKEN_PIPE


def _run(argv: list[str], out: TextIO, err: TextIO) -> int:
    """Parse and run one command; every error becomes one line on ``err`` and an exit code."""
    try:
        try:
            args = build_parser().parse_args(attach_point_values(argv))
        except SystemExit as exit_:  # argparse: --help (0) or a usage error (2, message already printed)
            return int(exit_.code or 0)
        code = command_runner(args.command)(args, argv, out, err)
        raise_if_signalled()  # a signal swallowed by a third-party import still ends the run
        return code
    except BrokenPipeError:
        return _quiet_broken_pipe(out)
    except (Exception, KeyboardInterrupt) as error:
        # After a signal, the run ends as interrupted whatever a library turned the interruption into.
        message, code = exit_for(received_interruption() or error)
        if code == EXIT_INTERNAL and os.environ.get("MESH_GRASP_TRACEBACK"):
            raise  # a bug, and the traceback was asked for
    print(f"mesh-grasp: error: {' '.join(message.split())}", file=err)
    return code


def main(argv: Sequence[str] | None = None, *, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """Run ``mesh-grasp`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    SIGTERM raises :class:`~graspqp.app.exits.Terminated` (a KeyboardInterrupt) for the
    run (:mod:`~graspqp.app.interrupts`), so SIGTERM and Ctrl-C take one path: output
    temporaries are removed, nothing is written, one line on stderr, exit 143 or 130. A closed stdout (``| head -1``) ends the
    command quietly with exit 141, as a Unix tool killed by SIGPIPE.
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        with handle_signals():
            return _run(argv, out, err)
    except KeyboardInterrupt as error:  # a signal between the handlers above and the return
        message, code = exit_for(error)
        print(f"mesh-grasp: error: {message}", file=err)
        return code


if __name__ == "__main__":
    sys.exit(main())
