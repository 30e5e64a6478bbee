"""The meshes bundled with the repository (``meshes/*.stl``), by name.

Standard library only: ``mesh-grasp --help`` lists these names without loading numpy or
trimesh (:mod:`graspqp.geometry.meshes` loads the files and re-exports both names).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["MESH_DIR", "bundled_meshes"]

MESH_DIR = Path(__file__).resolve().parent.parent.parent / "meshes"


def bundled_meshes() -> dict[str, Path]:
    """Name -> path of each mesh in the repository's ``meshes/`` (e.g. ``"towel_roll"``).

    Found relative to the package (``graspqp/../meshes``), so it works from a source
    checkout or an editable install; empty if that directory is absent.
    """
    if not MESH_DIR.is_dir():
        return {}
    return {path.stem: path for path in sorted(MESH_DIR.glob("*.stl"))}
