"""Deprecated home of the object loaders, kept for one release: import from ``graspqp`` instead.

``graspqp.objects`` re-exports what it held: mesh files and the bundled meshes
(:mod:`graspqp.geometry.meshes`), mesh repair (:mod:`graspqp.geometry.repair`) and specs /
the surface factory (:mod:`graspqp.surfaces.load`).
"""

from .geometry.meshes import MESH_FORMATS, bundled_meshes, load_mesh
from .geometry.repair import RepairReport, repair_mesh
from .surfaces.load import SPEC_KINDS, load_surface, parse_spec

__all__ = [
    "MESH_FORMATS",
    "RepairReport",
    "SPEC_KINDS",
    "bundled_meshes",
    "load_mesh",
    "load_surface",
    "parse_spec",
    "repair_mesh",
]
