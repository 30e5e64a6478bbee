"""The MuJoCo model of one grasp, built in memory with MjSpec (no files).

Bodies, in the world frame of the grasp:

* ``object``: a free body at the object's centroid with mass m and the inertia m · I₁ of its
  shape (:attr:`PhysicsObject.unit_inertia`); its geoms are the MuJoCo primitive of an
  analytic object, or one convex mesh geom per part (:mod:`graspqp.physics.decompose`).
* ``finger<i>``: a body at fingertip centre cᵢ whose x axis is the press direction dᵢ, on a
  slide joint along that axis (q = 0 at cᵢ, q > 0 into the object), carrying the fingertip
  sphere of radius ρ; driven by a position servo of stiffness kₚ = F / δ and damping
  k_v = 2 ζ √(kₚ m_f), so that at q = 0 with the target at δ it pushes with F along dᵢ.
* ``hand<j>``: one body per palm or link, its geom at the body's origin; a child of its
  finger's body (a link rides with its fingertip) or of the world (the palm).

Only hand–object pairs collide (contype/conaffinity), all with the same friction
(μ, γ, 0), condim, solref and solimp (:class:`~graspqp.physics.settings.ContactSettings`).

Compiling is the slow part (MuJoCo processes every mesh part), and a batch of grasps on one
object only moves the hand. So every hand body's geom sits at its body's origin and every
slide is along its body's own x axis: a grasp with the same layout (finger count, ρ, hand
body shapes and sizes) is then :func:`repose`-d into a compiled model by changing body
poses only, followed by ``mj_setConst`` for the constants that depend on them. The model is
the one compiling would give (same flags: slides stay axis-aligned in their frames), which
``tests/physics/test_model.py`` checks by comparing whole runs.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .decompose import ConvexParts
from .deps import import_mujoco
from .errors import PhysicsError
from .grasp import HandBody, PhysicsGrasp
from .settings import GRAVITY, ProtocolSettings
from .solid import PhysicsObject

__all__ = ["MODEL_CACHE_SIZE", "SimModel", "build_model", "fingertip_gaps", "layout", "model_for", "repose", "start_penetration"]

#: Compiled models kept for reuse (one per object, parts, settings and grasp layout).
MODEL_CACHE_SIZE = 8

_OBJECT_BITS = (1, 2)  # contype, conaffinity: the object touches hand geoms only
_HAND_BITS = (2, 1)


@dataclass(frozen=True, eq=False)
class SimModel:
    """A compiled model and where its parts are.

    Attributes:
        model: the ``mujoco.MjModel``.
        object_body: body id of the object.
        object_geoms: geom ids of the object's collision geoms.
        finger_geoms: (k,) geom ids of the fingertip spheres.
        hand_geoms: geom ids of every hand geom (fingertips, links, palm).
        finger_qpos: (k,) qpos addresses of the finger slide joints.
        start: finger position (metres along dᵢ) at the start: −approach · L.
        target: the servo target after the squeeze: δ = compliance · L.
        grip_force: F, each finger's nominal push (N).
        length: the object's characteristic length L (m).
        layout: the grasp layout the model was built for (:func:`layout`).
        finger_bodies: (k,) body ids of the fingers.
        hand_bodies: body ids of the palm and links, in the grasp's order.
    """

    model: Any
    object_body: int
    object_geoms: NDArray[np.int64]
    finger_geoms: NDArray[np.int64]
    hand_geoms: NDArray[np.int64]
    finger_qpos: NDArray[np.int64]
    start: float
    target: float
    grip_force: float
    length: float
    layout: tuple
    finger_bodies: NDArray[np.int64]
    hand_bodies: NDArray[np.int64]


def layout(grasp: PhysicsGrasp) -> tuple:
    """What a compiled model fixes about a grasp: finger count, ρ, each hand body's shape, size and finger."""
    bodies = tuple((b.shape, tuple(b.half_extents.tolist()), b.finger) for b in grasp.bodies)
    return (grasp.finger_count, float(grasp.fingertip_radius), bodies)


def _frame(direction: NDArray[np.float64]) -> NDArray[np.float64]:
    """A rotation whose first column is the unit ``direction`` (the slide axis of a finger)."""
    helper = np.eye(3)[int(np.argmin(np.abs(direction)))]
    second = np.cross(direction, helper)
    second /= np.linalg.norm(second)
    return np.column_stack([direction, second, np.cross(direction, second)])


def _poses(grasp: PhysicsGrasp) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """(position, rotation) of every finger body, then of every hand body relative to its parent."""
    fingers = [(grasp.centers[i], _frame(grasp.press_directions[i])) for i in range(grasp.finger_count)]
    poses = list(fingers)
    for body in grasp.bodies:
        if body.finger is None:
            poses.append((body.translation, body.rotation))
        else:
            origin, axes = fingers[body.finger]
            poses.append((axes.T @ (body.translation - origin), axes.T @ body.rotation))
    return poses


def _quaternion(mujoco: Any, rotation: NDArray[np.float64]) -> list[float]:
    quaternion = np.zeros(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(rotation).ravel())
    return quaternion.tolist()


def build_model(obj: PhysicsObject, grasp: PhysicsGrasp, settings: ProtocolSettings,
                parts: ConvexParts | None = None) -> SimModel:
    """Build and compile the model of ``grasp`` on ``obj`` (``parts``: a mesh object's convex parts).

    Raises:
        PhysicsNotAvailable: MuJoCo is not installed.
        PhysicsError: MuJoCo refused the model (its message is kept).
    """
    mujoco = import_mujoco()
    length = obj.characteristic_length
    spec = mujoco.MjSpec()
    _set_options(mujoco, spec, settings)
    friction = [settings.mu, settings.torsion_length(length), 0.0]
    body = spec.worldbody.add_body(name="object", pos=obj.centroid.tolist())
    body.add_freejoint(name="object")
    body.explicitinertial = True
    body.ipos, body.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]  # unset, MuJoCo would move the centre of mass
    body.mass = settings.mass
    inertia = settings.mass * obj.unit_inertia
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    _add_object_geoms(mujoco, spec, body, obj, parts, friction, settings)
    grip = settings.grip_factor * settings.mass * GRAVITY
    delta = settings.compliance * length
    finger_mass = settings.finger_mass_ratio * settings.mass
    stiffness = grip / delta
    damping = 2.0 * settings.damping_ratio * np.sqrt(stiffness * finger_mass)
    poses = _poses(grasp)
    fingers = []
    for index in range(grasp.finger_count):
        fingers.append(_add_finger(mujoco, spec, grasp.fingertip_radius, poses[index], index, finger_mass, friction, settings))
        actuator = spec.add_actuator(name=f"servo{index}", target=f"slide{index}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=float(stiffness), kv=float(damping))
    for number, hand_body in enumerate(grasp.bodies):
        parent = spec.worldbody if hand_body.finger is None else fingers[hand_body.finger]
        _add_hand_body(mujoco, parent, hand_body, number, poses[grasp.finger_count + number], friction, settings)
    try:
        model = spec.compile()
    except Exception as error:  # MuJoCo raises ValueError with its compiler message
        raise PhysicsError(f"MuJoCo could not compile the grasp's model: {error}", "compile") from None
    return _locate(mujoco, model, grasp, -settings.approach * length, delta, grip, length)


def _set_options(mujoco: Any, spec: Any, settings: ProtocolSettings) -> None:
    contact = settings.contact
    option = spec.option
    option.gravity = [0.0, 0.0, 0.0]
    option.timestep = contact.timestep
    option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC if contact.cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    option.impratio = contact.impratio
    option.noslip_iterations = contact.noslip_iterations
    option.iterations = contact.iterations
    option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def _contact_geom(geom: Any, bits: tuple[int, int], friction: list[float], settings: ProtocolSettings) -> None:
    """The same contact model on every geom, so MuJoCo's mixing of two geoms changes nothing."""
    contact = settings.contact
    geom.contype, geom.conaffinity = bits
    geom.condim = contact.condim
    geom.friction = friction
    geom.solref = list(contact.solref)
    geom.solimp = list(contact.solimp)


def _add_object_geoms(mujoco: Any, spec: Any, body: Any, obj: PhysicsObject, parts: ConvexParts | None,
                      friction: list[float], settings: ProtocolSettings) -> None:
    centroid = obj.centroid
    kinds = {"sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
             "box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER}
    if obj.kind != "mesh":
        size = np.zeros(3)
        size[: obj.size.shape[0]] = obj.size
        geom = body.add_geom(name="object0", type=kinds[obj.kind], size=size.tolist(), pos=(obj.center - centroid).tolist())
        _contact_geom(geom, _OBJECT_BITS, friction, settings)
        return
    if parts is None:
        raise PhysicsError("a mesh object needs its convex parts (graspqp.physics.decompose.convex_parts)", "compile")
    for index, (vertices, faces) in enumerate(zip(parts.vertices, parts.faces)):
        mesh = spec.add_mesh(name=f"part{index}")
        mesh.uservert = (vertices - centroid).ravel().tolist()
        mesh.userface = faces.ravel().tolist()
        geom = body.add_geom(name=f"object{index}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"part{index}")
        _contact_geom(geom, _OBJECT_BITS, friction, settings)


def _add_finger(mujoco: Any, spec: Any, rho: float, pose: tuple[NDArray[np.float64], NDArray[np.float64]],
                index: int, mass: float, friction: list[float], settings: ProtocolSettings) -> Any:
    finger = spec.worldbody.add_body(name=f"finger{index}", pos=pose[0].tolist(), quat=_quaternion(mujoco, pose[1]))
    finger.explicitinertial = True
    finger.ipos, finger.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
    finger.mass = mass
    finger.inertia = [0.4 * mass * rho * rho] * 3
    finger.add_joint(name=f"slide{index}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1.0, 0.0, 0.0])
    geom = finger.add_geom(name=f"fingertip{index}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[rho, 0.0, 0.0])
    _contact_geom(geom, _HAND_BITS, friction, settings)
    return finger


def _add_hand_body(mujoco: Any, parent: Any, body: HandBody, number: int,
                   pose: tuple[NDArray[np.float64], NDArray[np.float64]], friction: list[float],
                   settings: ProtocolSettings) -> None:
    holder = parent.add_body(name=f"hand{number}", pos=pose[0].tolist(), quat=_quaternion(mujoco, pose[1]))
    size = np.zeros(3)
    size[: body.half_extents.shape[0]] = body.half_extents
    kind = mujoco.mjtGeom.mjGEOM_BOX if body.shape == "box" else mujoco.mjtGeom.mjGEOM_SPHERE
    # Massless: a link adds nothing to its finger's moving mass (the finger_mass_ratio is all of it).
    geom = holder.add_geom(name=f"hand_{body.name}", type=kind, size=size.tolist(), density=0.0)
    _contact_geom(geom, _HAND_BITS, friction, settings)


def _locate(mujoco: Any, model: Any, grasp: PhysicsGrasp, start: float, target: float, grip: float,
            length: float) -> SimModel:
    """Ids and addresses of the model's parts."""
    def body(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

    count = grasp.finger_count
    object_body = body("object")
    geom_bodies = np.asarray(model.geom_bodyid)
    fingers = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"fingertip{i}") for i in range(count)])
    joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"slide{i}") for i in range(count)]
    return SimModel(
        model=model,
        object_body=object_body,
        object_geoms=np.flatnonzero(geom_bodies == object_body),
        finger_geoms=fingers,
        hand_geoms=np.flatnonzero(geom_bodies != object_body),
        finger_qpos=np.asarray(model.jnt_qposadr)[joints],
        start=start,
        target=target,
        grip_force=grip,
        length=length,
        layout=layout(grasp),
        finger_bodies=np.array([body(f"finger{i}") for i in range(count)], dtype=np.int64),
        hand_bodies=np.array([body(f"hand{j}") for j in range(len(grasp.bodies))], dtype=np.int64),
    )


def repose(sim: SimModel, grasp: PhysicsGrasp) -> SimModel:
    """Move ``sim``'s hand to ``grasp`` (same :func:`layout`) in place: body poses, then ``mj_setConst``.

    Raises:
        PhysicsError: the grasp's layout differs from the model's.
    """
    mujoco = import_mujoco()
    if layout(grasp) != sim.layout:
        raise PhysicsError(f"cannot repose a model built for {sim.layout} to a grasp of layout {layout(grasp)}", "compile")
    model = sim.model
    for body, (position, rotation) in zip(np.concatenate([sim.finger_bodies, sim.hand_bodies]), _poses(grasp)):
        model.body_pos[body] = position
        model.body_quat[body] = _quaternion(mujoco, rotation)
    mujoco.mj_setConst(model, mujoco.MjData(model))
    return sim


_MODELS: "OrderedDict[tuple, SimModel]" = OrderedDict()


def _parts_key(parts: ConvexParts | None) -> tuple:
    """What identifies the collision shape: the decomposition's cache key, or the parts' own content."""
    if parts is None:
        return ("primitive",)
    if parts.key:
        return (parts.method, parts.key)
    return (parts.method, tuple(hashlib.sha256(v.tobytes()).hexdigest() for v in parts.vertices))


def model_for(obj: PhysicsObject, grasp: PhysicsGrasp, settings: ProtocolSettings,
              parts: ConvexParts | None = None) -> SimModel:
    """:func:`build_model`, or a cached model of the same object (by content), collision shape,
    settings and layout, :func:`repose`-d to ``grasp``."""
    key = (obj.content_hash(), _parts_key(parts), settings, layout(grasp))
    sim = _MODELS.get(key)
    if sim is not None:
        _MODELS.move_to_end(key)
        return repose(sim, grasp)
    sim = build_model(obj, grasp, settings, parts)
    _MODELS[key] = sim
    while len(_MODELS) > MODEL_CACHE_SIZE:
        _MODELS.popitem(last=False)
    return sim


def fingertip_gaps(sim: SimModel, data: Any) -> NDArray[np.float64]:
    """(k,) signed distance (m) of each fingertip at its nominal centre from the object's collision shape.

    A fingertip tangent to the object at its contact has gap 0, so |gap| is how far the
    contact lies from the surface MuJoCo collides with (the decomposition's error there, or
    the convex hull's); gap < 0 is penetration. Leaves ``data`` at the nominal pose.
    """
    mujoco = import_mujoco()
    data.qpos[sim.finger_qpos] = 0.0
    mujoco.mj_kinematics(sim.model, data)
    reach = 2.0 * sim.length
    gaps = np.empty(sim.finger_geoms.shape[0])
    for row, finger in enumerate(sim.finger_geoms):
        gaps[row] = min(mujoco.mj_geomDistance(sim.model, data, int(finger), int(part), reach, None)
                        for part in sim.object_geoms)
    return gaps


def start_penetration(sim: SimModel, data: Any) -> tuple[float, str]:
    """The deepest penetration (m, ≥ 0) of any hand geom into the object in ``data``'s pose, and its geom's name."""
    mujoco = import_mujoco()
    mujoco.mj_forward(sim.model, data)
    deepest, name = 0.0, ""
    hand = set(sim.hand_geoms.tolist())
    for index in range(data.ncon):
        contact = data.contact[index]
        pair = (int(contact.geom1), int(contact.geom2))
        if -contact.dist > deepest and (pair[0] in hand or pair[1] in hand):
            deepest = -float(contact.dist)
            geom = pair[0] if pair[0] in hand else pair[1]
            name = mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_GEOM, geom) or str(geom)
    return deepest, name
