"""OBJECT of the command line as a surface, with what the report says about where it came from.

Repairs made while loading a mesh arrive as :class:`~graspqp.errors.GraspQPWarning`; each is
shown once as a ``mesh-grasp: warning:`` line and kept for the report's ``object.repairs``.
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, TextIO

from ..errors import GraspQPWarning, InvalidInputError, MeshError
from .exits import EXIT_INPUT, CommandError
from .interrupts import raise_if_signalled

__all__ = ["DEFAULT_OBJECT", "DEFAULT_ANALYTIC_OBJECT", "LoadedObject", "default_object", "load_object", "reported_warnings"]

#: OBJECT when none is given: the paper's towel roll (cylinder, 0.10 m x 0.20 m).
DEFAULT_OBJECT = "towel_roll"
#: Used instead when the bundled meshes are absent (an installed wheel without meshes/).
DEFAULT_ANALYTIC_OBJECT = "cylinder:0.05,0.2"


@dataclass
class LoadedObject:
    """A surface and what the report says about where it came from."""

    surface: Any
    info: dict[str, Any] = field(default_factory=dict)


@contextlib.contextmanager
def reported_warnings(stream: TextIO, collected: list[str]) -> Iterator[None]:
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


def default_object() -> str:
    """:data:`DEFAULT_OBJECT` if the bundled meshes are installed, else :data:`DEFAULT_ANALYTIC_OBJECT`."""
    from ..geometry.meshes import bundled_meshes

    return DEFAULT_OBJECT if DEFAULT_OBJECT in bundled_meshes() else DEFAULT_ANALYTIC_OBJECT


def load_object(text: str, finger_radius: float, stream: TextIO = sys.stderr) -> LoadedObject:
    """The surface for OBJECT, with the report's ``object`` fields.

    Raises:
        CommandError: EXIT_INPUT for a bad spec or an unusable mesh.
    """
    from ..geometry.meshes import bundled_meshes
    from ..surfaces.load import load_surface

    repairs: list[str] = []
    try:
        with reported_warnings(stream, repairs):
            surface = load_surface(text, finger_radius)
    except (MeshError, InvalidInputError) as error:
        raise CommandError(str(error), EXIT_INPUT) from None
    raise_if_signalled()  # trimesh's import swallows a Ctrl-C raised inside it: stop now, not at the end
    bundled = bundled_meshes()
    is_mesh = hasattr(surface, "mesh") or type(surface).__name__ == "OffsetSurface"
    if os.path.exists(text):  # os.path: a spec too long for a file name is not a file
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
