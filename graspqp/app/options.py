"""argparse ``type=`` validators of the ``mesh-grasp`` options.

Each takes the option's text and returns its value or raises
:class:`argparse.ArgumentTypeError`, which argparse turns into a one-line usage error
(exit code :data:`~graspqp.app.exits.EXIT_USAGE`).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any, Callable

from ..ranges import (
    LENGTH_MAX, MASS_MAX, MASS_MIN, MAX_BATCH, MAX_EDGES, MAX_NOISE_SAMPLES, MAX_RESTARTS, MAX_SEED, MAX_STEPS, MU_MAX, TOL_MAX,
)

__all__ = [
    "COUNT", "SEED", "MAX_STEPS_OPTION", "TOLERANCE", "FINGER_RADIUS", "FRICTION", "HEIGHT", "MASS", "RESTARTS", "TRIAL_INDEX",
    "NOISE_SAMPLES", "NOISE_MM", "NOISE_DEGREES", "BENCH_MAX_PROBLEMS", "BENCH_MAX_REPEATS", "BENCH_MAX_LP_GRASPS",
    "integer_in", "number_in", "finite_float", "positive_float", "nonnegative_float", "positive_int", "nonnegative_int",
    "cone_edges", "output_path", "folder_path", "trial_indices",
]


def _bounds(low: float, high: float, above: bool) -> str:
    """">= low and <= high" (">" when ``above``; an infinite bound is left out)."""
    parts = [f"{'>' if above else '>='} {low:g}"] if math.isfinite(low) else []
    parts += [f"<= {high:g}"] if math.isfinite(high) else []
    return " and ".join(parts)


def _number(text: str, *, low: float, high: float = math.inf, above: bool = False, integer: bool = False) -> Any:
    """``text`` as a finite number with low <= value <= high (low < value when ``above``)."""
    try:
        value = int(text) if integer else float(text)
    except ValueError:  # also a number of more digits than Python converts (4300)
        raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if integer else 'a number'}") from None
    finite = integer or math.isfinite(value)  # an int of 400 digits has no float: compare it as an int
    if not finite or not low <= value <= high or (above and value == low):
        bounds = _bounds(low, high, above)
        kind = "an integer" if integer else ("finite and" if bounds else "finite")  # "finite and >= 0", "an integer >= 1 and <= 100"
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise argparse.ArgumentTypeError(f"{shown!r} must be {kind} {bounds}".rstrip())
    return value


def integer_in(low: float, high: float) -> Callable[[str], int]:
    """An option type: an integer with low <= value <= high (``parse.bounds`` says so)."""

    def parse(text: str) -> int:
        return _number(text, low=low, high=high, integer=True)

    parse.__name__ = f"integer {_bounds(low, high, False)}"
    parse.bounds = (low, high, False, True)  # type: ignore[attr-defined]  (low, high, above, integer)
    return parse


def number_in(low: float, high: float, *, above: bool = False) -> Callable[[str], float]:
    """An option type: a finite number with low <= value <= high (low < value when ``above``)."""

    def parse(text: str) -> float:
        return _number(text, low=low, high=high, above=above)

    parse.__name__ = f"number {_bounds(low, high, above)}"
    parse.bounds = (low, high, above, False)  # type: ignore[attr-defined]
    return parse


finite_float = number_in(-math.inf, math.inf)
"""A finite number (of either sign)."""
positive_float = number_in(0.0, math.inf, above=True)
"""A finite number > 0."""
nonnegative_float = number_in(0.0, math.inf)
"""A finite number >= 0."""
positive_int = integer_in(1, math.inf)
"""An integer >= 1."""
nonnegative_int = integer_in(0, math.inf)
"""An integer >= 0."""
cone_edges = integer_in(3, MAX_EDGES)
"""A friction-cone edge count, an integer 3 ... MAX_EDGES = 64."""


# The options' valid ranges (README "Valid ranges"): the library's own limits
# (graspqp/_validate.py), checked here too so that a value outside them is a usage error
# naming the option (exit 2) before anything is loaded.
COUNT = integer_in(1, MAX_BATCH)
"""--trials of refine and dataset, dataset's --chunk: 1 ... 100,000."""
SEED = integer_in(0, MAX_SEED)
"""Every --seed: 0 ... 2^62."""
MAX_STEPS_OPTION = integer_in(0, MAX_STEPS)
"""--max-steps: 0 ... 10^7."""
TOLERANCE = number_in(0.0, TOL_MAX, above=True)
"""--tol: 0 < tol <= 1."""
FINGER_RADIUS = number_in(0.0, LENGTH_MAX)
"""--finger-radius: 0 ... 10^3 m."""
FRICTION = number_in(0.0, MU_MAX)
"""--mu: 0 ... 10^3."""
HEIGHT = number_in(-LENGTH_MAX, LENGTH_MAX)
"""--table-height: within ±10^3 m."""
MASS = number_in(MASS_MIN, MASS_MAX)
"""--mass: 10^-6 ... 10^3 kg."""
RESTARTS = integer_in(0, MAX_RESTARTS)
"""refine's --restarts: 0 ... 100."""
TRIAL_INDEX = integer_in(0, MAX_BATCH - 1)
"""check's --trial, each of validate's --trials."""
NOISE_SAMPLES = integer_in(1, MAX_NOISE_SAMPLES)
"""--noise-samples: 1 ... 10,000 replays per grasp."""
NOISE_MM = number_in(0.0, 1000.0)
"""--noise-mm: 0 ... 1000 mm."""
NOISE_DEGREES = number_in(0.0, 180.0)
"""--noise-deg: 0 ... 180 degrees."""
BENCH_MAX_PROBLEMS, BENCH_MAX_REPEATS, BENCH_MAX_LP_GRASPS = 1000, 100, 10_000
"""bench's --problems, --repeats and --lp-grasps at most (a quick comparison stays quick)."""


def output_path(text: str) -> Path:
    """An output file name (not an existing directory)."""
    path = Path(text)
    if os.path.isdir(path):  # os.path: a name too long is not a directory (checked later, exit 5)
        raise argparse.ArgumentTypeError(f"{text!r} is a directory; give a file name")
    return path


def folder_path(text: str) -> Path:
    """A folder name (dataset's --out, --summary): not empty, which would silently mean the current folder."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} names no folder; give a folder name (. for this one)")
    return Path(text)


def trial_indices(text: str) -> list[int]:
    """Trial numbers ``i,j,...`` (each an integer >= 0, no repeats), in the order given."""
    parts = [part.strip() for part in text.split(",") if part.strip()]
    if not parts:
        raise argparse.ArgumentTypeError(f"{text!r} names no trial; give i,j,... (from 0)")
    indices = [TRIAL_INDEX(part) for part in parts]
    if len(set(indices)) != len(indices):
        raise argparse.ArgumentTypeError(f"{text!r} names a trial twice")
    return indices
