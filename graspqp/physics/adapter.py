"""The one place graspqp.physics reads the rest of graspqp: objects and grasps in, plain data out.

Only public names of the lower layers are used (the analytic surfaces, ``OffsetSurface``,
``load_surface``, ``RefineResult``, a hand's ``bodies(q)``), so that the physics
package survives the reorganisation of the packages it reads.

* :func:`as_object`: a :class:`~graspqp.physics.solid.PhysicsObject` from a graspqp surface
  (analytic ``Sphere``, ``Ellipsoid``, ``Box``, ``Cylinder``: MuJoCo's primitive of the same
  solid; ``OffsetSurface``: its mesh), a ``trimesh.Trimesh``, or a name/spec/path that
  ``load_surface`` accepts.
* :func:`as_grasp`: a :class:`~graspqp.physics.grasp.PhysicsGrasp` from a
  :class:`~graspqp.RefineResult` (its final fingertip centres, contacts and normals; with the
  ``hand`` it was refined with, the hand's palm and links at its final configuration);
  :func:`grasp_from_arrays` the same from those arrays (a report's final grasp).
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from .._validate import as_float_array
from ..refinement.result import RefineResult
from ..surfaces import Box, Cylinder, Ellipsoid, OffsetSurface, Sphere
from ..surfaces.load import load_surface
from ..errors import InvalidInputError
from .grasp import HandBody, PhysicsGrasp, unit_rows
from .solid import PhysicsObject

__all__ = ["POINT_FINGERTIP_FRACTION", "as_grasp", "as_object", "grasp_from_arrays", "hand_bodies"]

#: A grasp refined with point contacts (ρ = 0) is simulated with fingertips of this radius (· L).
POINT_FINGERTIP_FRACTION = 0.05

# Any ρ > 0 will do when loading a surface by name only for its object's shape.
_SHAPE_ONLY_RADIUS = 0.01


def as_object(target: Any) -> PhysicsObject:
    """The object to simulate, from a surface, a mesh, a name or spec string, or itself.

    Raises:
        InvalidInputError: a type that describes no object.
        MeshError, UnknownNameError: from ``load_surface`` for a bad name or file.
    """
    import trimesh

    if isinstance(target, PhysicsObject):
        return target
    if isinstance(target, (str,)) or hasattr(target, "__fspath__"):
        return as_object(load_surface(target, fingertip_radius=_SHAPE_ONLY_RADIUS))
    if isinstance(target, trimesh.Trimesh):
        return PhysicsObject.from_mesh(target, name=str(target.metadata.get("file_name", "")))
    if isinstance(target, Sphere):
        return PhysicsObject.sphere(target.radius, target.center)
    if isinstance(target, Ellipsoid):
        return PhysicsObject.ellipsoid(target.semi_axes, target.center)
    if isinstance(target, Box):
        return PhysicsObject.box(target.half_extents, target.center)
    if isinstance(target, Cylinder):
        return PhysicsObject.cylinder(target.radius, target.height / 2.0, target.center)
    if isinstance(target, OffsetSurface):
        mesh = target.to_mesh()
        return PhysicsObject.from_mesh(mesh, name=str(mesh.metadata.get("file_name", "")))
    if hasattr(target, "to_mesh"):
        return as_object(target.to_mesh())
    raise InvalidInputError(
        f"cannot simulate a {type(target).__name__}: give a graspqp surface, a trimesh.Trimesh, "
        "a bundled mesh name, a mesh path or a spec such as 'sphere:0.05'",
        "surface",
    )


def as_grasp(grasp: Any, surface: Any = None, *, hand: Any = None, fingertip_radius: float | None = None,
             length: float | None = None) -> PhysicsGrasp:
    """The grasp to simulate, from a RefineResult (with its surface and hand) or itself.

    Args:
        grasp: a :class:`PhysicsGrasp` (returned as is) or a :class:`~graspqp.RefineResult`.
        surface: the surface the result was refined on (its ρ is the fingertip radius).
        hand: the hand the result was refined with, for its palm and links at the final
            configuration (None: free fingertips).
        fingertip_radius: ρ to simulate with; default the surface's, or
            :data:`POINT_FINGERTIP_FRACTION` · L for a point-contact surface (ρ = 0).
        length: L for that default (the object's characteristic length).

    Raises:
        InvalidInputError: neither type, NaN in the result, or shapes that do not match.
    """
    if isinstance(grasp, PhysicsGrasp):
        return grasp
    if not isinstance(grasp, RefineResult):
        raise InvalidInputError(
            f"grasp must be a graspqp RefineResult or a PhysicsGrasp, got {type(grasp).__name__}", "grasp")
    configuration = None if grasp.configuration is None else grasp.configuration[-1]
    return grasp_from_arrays(grasp.points, grasp.contacts, grasp.normals, surface, hand=hand,
                             configuration=configuration, fingertip_radius=fingertip_radius, length=length)


def grasp_from_arrays(points: Any, contacts: Any, normals: Any, surface: Any = None, *, hand: Any = None,
                      configuration: Any = None, fingertip_radius: float | None = None,
                      length: float | None = None) -> PhysicsGrasp:
    """The grasp to simulate from a final grasp as arrays (a RefineResult's, or a report's).

    Args:
        points, contacts, normals: (k, 3) fingertip centres, contacts and outward normals.
        surface: the surface the grasp was refined on (its ρ is the fingertip radius).
        hand: the hand, for its palm and links at ``configuration`` (None: free fingertips).
        configuration: (n,) the hand's final configuration q (ignored without a hand).
        fingertip_radius, length: as :func:`as_grasp`.

    Raises:
        InvalidInputError: NaN, or shapes that do not match.
    """
    points = as_float_array(points, "points")
    contacts = as_float_array(contacts, "contacts")
    normals = as_float_array(normals, "normals")
    surface_rho = float(getattr(surface, "fingertip_radius", 0.0) or 0.0)
    rho = fingertip_radius if fingertip_radius is not None else surface_rho
    if rho <= 0.0:
        scale = length if length is not None else float(getattr(surface, "characteristic_length", 0.0))
        rho = POINT_FINGERTIP_FRACTION * scale
    bodies: tuple[HandBody, ...] = ()
    press = None
    if hand is not None and configuration is not None:
        bodies = hand_bodies(hand, configuration, contacts.shape[0])
        if bodies and contacts.shape[0] == 2:
            # A gripper's fingers close along the fingertip line, towards each other.
            line = points[1] - points[0]
            press = unit_rows(np.stack([line, -line]), "fingertip line")
    if rho == surface_rho and surface_rho > 0.0:
        return PhysicsGrasp(points, contacts, normals, rho, bodies, press)
    return PhysicsGrasp.from_contacts(contacts, normals, rho, bodies, press)


def hand_bodies(hand: Any, configuration: Any, finger_count: int) -> tuple[HandBody, ...]:
    """A hand's palm and links at ``configuration`` as :class:`HandBody` (fingertips left out).

    A body whose name ends in a finger number i ("link1") moves with fingertip i − 1; others
    (the palm) are fixed.
    """
    converted = []
    for body in hand.bodies(np.asarray(configuration, dtype=np.float64)):
        if getattr(body, "kind", "") == "fingertip":
            continue
        size = np.asarray(body.size, dtype=np.float64)
        match = re.search(r"(\d+)$", body.name)
        finger = int(match.group(1)) - 1 if match and body.kind == "link" else None
        if finger is not None and not 0 <= finger < finger_count:
            finger = None
        converted.append(HandBody(body.name, body.shape, size / 2.0 if body.shape == "box" else size,
                                  np.asarray(body.rotation), np.asarray(body.translation), finger))
    return tuple(converted)
