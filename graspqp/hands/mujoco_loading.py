"""Loading a hand model through MuJoCo's compiler: MJCF as it is, URDF with a compiler tag.

MuJoCo reads both formats (``mujoco.MjModel.from_xml_path``). A URDF needs two things its
format cannot say, so they are added as a ``<mujoco><compiler .../></mujoco>`` element
before compiling (values the file already sets are kept):

* ``fusestatic="false"``: MuJoCo merges links joined by fixed joints into their parent,
  and a fingertip link (``<link name="tip"/>`` on a fixed joint) would lose its name;
* mesh files: URDF meshes are usually ``package://<pkg>/meshes/x.stl``; each is resolved
  to a file below the URDF's folder (or a parent folder) and passed as an absolute path,
  with ``strippath="false"`` so MuJoCo does not cut it back to its base name.

URDF ``<mimic>`` joints arrive as MuJoCo joint equalities (checked by the tests), so one
reading of couplings (:mod:`graspqp.hands.model_description`) serves both formats.
"""

from __future__ import annotations

import importlib
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from types import ModuleType
from typing import Any

from ..errors import HandModelError, HandsNotAvailable

__all__ = ["import_mujoco", "load_model"]


def import_mujoco() -> ModuleType:
    """The ``mujoco`` module, or :class:`~graspqp.errors.HandsNotAvailable` naming the extra."""
    try:
        return importlib.import_module("mujoco")
    except ImportError as error:
        raise HandsNotAvailable(str(error)) from None


def load_model(path: str | Path) -> Any:
    """The compiled ``mujoco.MjModel`` of an MJCF (``.xml``/``.mjcf``) or URDF (``.urdf``) file.

    Raises:
        HandModelError: a missing or unreadable file, or one MuJoCo refuses (its message, one line).
        HandsNotAvailable: MuJoCo is not installed.
    """
    mujoco = import_mujoco()
    file = Path(path)
    if not file.is_file():
        raise HandModelError(str(path), "no such file")
    try:
        if _is_urdf(file):
            return mujoco.MjModel.from_xml_string(_urdf_with_compiler(file))
        return mujoco.MjModel.from_xml_path(str(file))
    except (ValueError, OSError, ElementTree.ParseError) as error:
        reason = " ".join(str(error).split())
        raise HandModelError(str(path), f"does not load: {reason}") from None


def _is_urdf(file: Path) -> bool:
    if file.suffix.lower() == ".urdf":
        return True
    try:
        return ElementTree.parse(file).getroot().tag == "robot"
    except ElementTree.ParseError:
        return False


def _urdf_with_compiler(file: Path) -> str:
    """The URDF's text with the compiler settings above and every mesh file made absolute."""
    tree = ElementTree.parse(file)
    root = tree.getroot()
    extension = root.find("mujoco")
    if extension is None:
        extension = ElementTree.SubElement(root, "mujoco")
    compiler = extension.find("compiler")
    if compiler is None:
        compiler = ElementTree.SubElement(extension, "compiler")
    compiler.attrib.setdefault("fusestatic", "false")
    compiler.attrib.setdefault("discardvisual", "true")
    compiler.attrib["strippath"] = "false"
    for mesh in root.iter("mesh"):
        name = mesh.get("filename")
        if name:
            mesh.set("filename", str(_resolve_mesh(file, name)))
    return ElementTree.tostring(root, encoding="unicode")


def _resolve_mesh(urdf: Path, name: str) -> Path:
    """A URDF mesh reference as an existing file: plain paths relative to the URDF's folder;
    ``package://pkg/rest`` as ``rest`` below the URDF's folder or one of its parents."""
    if name.startswith("file://"):
        name = name[len("file://"):]
    candidates: list[Path] = []
    if name.startswith("package://"):
        rest = Path(name[len("package://"):])
        tail = Path(*rest.parts[1:]) if len(rest.parts) > 1 else rest
        for folder in [urdf.parent, *urdf.parent.parents][:4]:
            candidates += [folder / rest, folder / tail]
    else:
        given = Path(name)
        candidates = [given] if given.is_absolute() else [urdf.parent / given]
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve()
    raise HandModelError(str(urdf), f"mesh file {name!r} not found (looked for {', '.join(map(str, candidates[:4]))})")
