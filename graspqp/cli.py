"""The ``mesh-grasp`` command line.

``mesh-grasp refine [OBJECT]`` refines random grasps on OBJECT (an analytic spec such as
``ellipsoid:0.03,0.06,0.09``) and prints, per trial, whether it converged, the final
residuals and contacts.

Exit codes: 0 success; 2 bad usage or input (a missing/unreadable mesh, a bad spec, NaN,
impossible options); 3 a solver failed.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

import numpy as np

from .errors import GraspQPError, InvalidInputError, NoSolutionFound

EXIT_OK = 0
EXIT_INPUT = 2
EXIT_SOLVER = 3
DEFAULT_OBJECT = "ellipsoid:0.03,0.06,0.09"


def _surface(spec: str, fingertip_radius: float):
    from . import surfaces

    kind, _, values = spec.partition(":")
    try:
        numbers = [float(value) for value in values.split(",")] if values else []
    except ValueError:
        raise InvalidInputError(f"bad numbers in object spec {spec!r}") from None
    makers = {
        ("sphere", 1): lambda: surfaces.Sphere(numbers[0], fingertip_radius=fingertip_radius),
        ("ellipsoid", 3): lambda: surfaces.Ellipsoid(numbers),
        ("box", 3): lambda: surfaces.Box(numbers, fingertip_radius=fingertip_radius),
        ("cylinder", 2): lambda: surfaces.Cylinder(numbers[0], numbers[1], fingertip_radius=fingertip_radius),
    }
    maker = makers.get((kind.lower(), len(numbers)))
    if maker is None:
        raise InvalidInputError(
            f"unknown object {spec!r}: use sphere:R, ellipsoid:A,B,C, box:X,Y,Z or cylinder:R,H (metres)"
        )
    return maker()


def _refine(args: argparse.Namespace) -> int:
    from .refine import refine_batch

    surface = _surface(args.object, args.finger_radius)
    starts = surface.sample(args.trials * args.contacts, rng=args.seed).reshape(args.trials, args.contacts, 3)
    results = refine_batch(surface, starts, args.law, max_steps=args.max_steps, tol=args.tol)
    if not args.quiet:
        print(f"{surface.describe()}  law={args.law}  contacts={args.contacts}  trials={args.trials}")
        print(f"{'trial':>5} {'converged':>9} {'steps':>6} {'|f|':>9} {'|m|/L':>9}  final contacts (m)")
        for index, result in enumerate(results):
            contacts = "  ".join("(" + ", ".join(f"{v:+.4f}" for v in point) + ")" for point in result.contacts)
            print(f"{index:>5} {str(result.converged):>9} {result.steps:>6} "
                  f"{result.force_error:9.2e} {result.moment_error:9.2e}  {contacts}")
    converged = sum(result.converged for result in results)
    print(f"{converged}/{len(results)} converged to unit frictionless equilibrium; "
          f"median steps {np.median([result.steps for result in results]):g}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mesh-grasp",
        description="Null-space grasp control: refine grasps from local surface normals.",
        epilog="exit codes: 0 ok, 2 bad input or usage, 3 solver failure",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    refine = commands.add_parser("refine", help="refine random grasps on an object")
    refine.add_argument("object", nargs="?", default=DEFAULT_OBJECT, help=f"analytic spec (default {DEFAULT_OBJECT})")
    refine.add_argument("--law", default="exact", choices=["exact", "approximate", "switching", "force", "moment"])
    refine.add_argument("--contacts", type=int, default=2, choices=[2, 3])
    refine.add_argument("--trials", type=int, default=5)
    refine.add_argument("--seed", type=int, default=0)
    refine.add_argument("--finger-radius", type=float, default=0.01, help="fingertip radius rho, metres")
    refine.add_argument("--max-steps", type=int, default=2000)
    refine.add_argument("--tol", type=float, default=1e-4)
    refine.add_argument("--quiet", action="store_true")
    refine.set_defaults(handler=_refine)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except NoSolutionFound as error:
        print(f"mesh-grasp: solver failure: {error}", file=sys.stderr)
        return EXIT_SOLVER
    except GraspQPError as error:
        print(f"mesh-grasp: error: {error}", file=sys.stderr)
        return EXIT_INPUT


if __name__ == "__main__":
    sys.exit(main())
