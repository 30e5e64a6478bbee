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
from typing import Any

__all__ = [
    "finite_float", "positive_float", "nonnegative_float", "positive_int", "nonnegative_int", "cone_edges", "output_path",
    "trial_indices",
]


def _number(text: str, *, minimum: float, strict: bool, integer: bool = False) -> Any:
    """``text`` as a finite number ``>= minimum`` (``> minimum`` when ``strict``)."""
    try:
        value = int(text) if integer else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if integer else 'a number'}") from None
    bad = not math.isfinite(value) or value < minimum or (strict and value == minimum)
    if bad:
        raise argparse.ArgumentTypeError(f"{text!r} must be finite and {'>' if strict else '>='} {minimum:g}")
    return value


def finite_float(text: str) -> float:
    """A finite number (of either sign: a height in metres)."""
    return _number(text, minimum=-math.inf, strict=False)


def positive_float(text: str) -> float:
    """A finite number > 0."""
    return _number(text, minimum=0.0, strict=True)


def nonnegative_float(text: str) -> float:
    """A finite number >= 0."""
    return _number(text, minimum=0.0, strict=False)


def positive_int(text: str) -> int:
    """An integer >= 1."""
    return _number(text, minimum=1, strict=False, integer=True)


def nonnegative_int(text: str) -> int:
    """An integer >= 0."""
    return _number(text, minimum=0, strict=False, integer=True)


def cone_edges(text: str) -> int:
    """A friction-cone edge count, an integer >= 3."""
    return _number(text, minimum=3, strict=False, integer=True)


def output_path(text: str) -> Path:
    """An output file name (not an existing directory)."""
    path = Path(text)
    if os.path.isdir(path):  # os.path: a name too long is not a directory (checked later, exit 5)
        raise argparse.ArgumentTypeError(f"{text!r} is a directory; give a file name")
    return path


def trial_indices(text: str) -> list[int]:
    """Trial numbers ``i,j,...`` (each an integer >= 0, no repeats), in the order given."""
    parts = [part.strip() for part in text.split(",") if part.strip()]
    if not parts:
        raise argparse.ArgumentTypeError(f"{text!r} names no trial; give i,j,... (from 0)")
    indices = [nonnegative_int(part) for part in parts]
    if len(set(indices)) != len(indices):
        raise argparse.ArgumentTypeError(f"{text!r} names a trial twice")
    return indices
