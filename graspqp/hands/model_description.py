"""What a compiled MuJoCo model says about a hand: joints, couplings, limits, fingertips, geoms.

Couplings become reduced coordinates. A MuJoCo joint equality (MJCF ``<equality><joint
polycoef="c0 c1 c2 c3 c4">``, and URDF ``<mimic multiplier offset>``, which MuJoCo compiles
to one) ties joint j₁ to joint j₂ by

    q₁ − q₁,ref = c₀ + c₁ (q₂ − q₂,ref) + c₂ (q₂ − q₂,ref)² + …

The linear ones (c₂ = c₃ = c₄ = 0) are honoured exactly: every joint value is an affine
function of the independent coordinates θ,

    q_joints = offset + C θ,                          C: (joints, coordinates)

so no step can break a coupling. A dependent joint's own range bounds its driver through
the same map (for c₁ > 0: (lo − a)/c₁ ≤ θ ≤ (hi − a)/c₁, a = the affine offset), so the
joint-limit rows keep every joint, dependent or not, inside its range. Anything that cannot
be modelled this way (nonlinear polynomials, connect/weld/tendon equalities, ball joints,
cycles) is listed in :attr:`ModelDescription.unsupported`, never silently dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CollisionGeom", "JointInfo", "ModelDescription", "describe_model"]

Array = NDArray[np.float64]

# mjtJoint and mjtGeom values (stable across MuJoCo 3.x).
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3
_GEOM_NAMES = {0: "plane", 1: "hfield", 2: "sphere", 3: "capsule", 4: "ellipsoid", 5: "cylinder", 6: "box", 7: "mesh",
               8: "sdf"}
_EQ_JOINT = 2
_EQ_NAMES = {0: "connect", 1: "weld", 2: "joint", 3: "tendon", 4: "flex"}


@dataclass(frozen=True)
class JointInfo:
    """One hinge or slide joint of the model.

    Attributes:
        name: the joint's name (``joint<i>`` when unnamed).
        index: MuJoCo joint id; ``dof``: its column in MuJoCo's Jacobians; ``qpos``: its qpos address.
        kind: "hinge" (radians) or "slide" (metres).
        range: (lo, hi), or None when unlimited.
        driver: the independent coordinate it follows (its own name when independent).
        ratio, offset: q = offset + ratio · θ_driver.
    """

    name: str
    index: int
    dof: int
    qpos: int
    kind: str
    range: tuple[float, float] | None
    driver: str
    ratio: float
    offset: float


@dataclass(frozen=True)
class CollisionGeom:
    """A collision geom: MuJoCo id, name, its shape and body, and what kind of hand body it is."""

    index: int
    name: str
    shape: str
    body: int
    body_name: str
    kind: str


@dataclass
class ModelDescription:
    """A model read as a hand (see the module docstring for the coupling map).

    Attributes:
        joints: every hinge/slide joint, in MuJoCo order.
        coordinates: the independent joint names (θ), in order.
        coupling: (joints, coordinates) C; ``offset``: (joints,).
        lower, upper: (coordinates,) bounds on θ (±inf where unbounded), from every joint's range.
        bound_sources: per coordinate, the joints whose ranges set its (lower, upper) bound.
        geoms: the collision geoms.
        unsupported: one line per thing that cannot be modelled.
        notes: one line per thing worked around (a root free joint ignored...).
    """

    joints: list[JointInfo]
    coordinates: list[str]
    coupling: Array
    offset: Array
    lower: Array
    upper: Array
    bound_sources: list[tuple[str, str]]
    geoms: list[CollisionGeom]
    unsupported: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def couplings(self) -> list[str]:
        """One line per coupled joint: ``"j2 = 0.1 + 0.5·j1"``."""
        return [f"{j.name} = {j.offset:g}" + (f" + {j.ratio:g}·{j.driver}" if j.driver else " (fixed)")
                for j in self.joints if j.driver != j.name]


def _name(model: Any, kind: Any, index: int, prefix: str) -> str:
    return _mj_name(model, kind, index) or f"{prefix}{index}"


def _mj_name(model: Any, kind: Any, index: int) -> str:
    import mujoco

    return mujoco.mj_id2name(model, kind, index) or ""


def _joint_rows(model: Any, unsupported: list[str], notes: list[str]) -> list[tuple[int, str, str]]:
    """(joint id, name, kind) of the hinge/slide joints; free and ball joints reported."""
    import mujoco

    rows = []
    for j in range(model.njnt):
        name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j, "joint")
        kind = int(model.jnt_type[j])
        if kind == _FREE:
            if model.body_parentid[model.jnt_bodyid[j]] == 0:
                notes.append(f"free joint {name!r} of the root body ignored: the floating wrist replaces it")
            else:
                unsupported.append(f"free joint {name!r} inside the hand")
        elif kind == _BALL:
            unsupported.append(f"ball joint {name!r} (only hinge and slide joints are modelled)")
        else:
            rows.append((j, name, "hinge" if kind == _HINGE else "slide"))
    return rows


def _joint_equalities(model: Any, names: dict[int, str], unsupported: list[str],
                      notes: list[str]) -> dict[int, tuple[int, float, float]]:
    """dependent joint id -> (driver joint id or −1, a, c₁): q_dep = a + c₁ q_driver."""
    import mujoco

    links: dict[int, tuple[int, float, float]] = {}
    for e in range(model.neq):
        label = _mj_name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e) or f"equality{e}"
        kind = int(model.eq_type[e])
        if kind != _EQ_JOINT:
            unsupported.append(f"{_EQ_NAMES.get(kind, str(kind))} equality {label!r} (only joint couplings are modelled)")
            continue
        if not bool(model.eq_active0[e]):
            notes.append(f"joint equality {label!r} is inactive in the model and not applied")
            continue
        first, second = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        c = [float(v) for v in model.eq_data[e, :5]]
        if first not in names or (second >= 0 and second not in names):
            unsupported.append(f"joint equality {label!r} couples a free or ball joint")
            continue
        if any(abs(v) > 0.0 for v in c[2:]):
            unsupported.append(f"joint equality {label!r} is nonlinear (polycoef {c}); only q1 = c0 + c1*q2 is modelled")
            continue
        if first in links:
            unsupported.append(f"joint {names[first]!r} is coupled by more than one equality")
            continue
        ref1 = float(model.qpos0[model.jnt_qposadr[first]])
        if second < 0:
            links[first] = (-1, ref1 + c[0], 0.0)
        else:
            ref2 = float(model.qpos0[model.jnt_qposadr[second]])
            links[first] = (second, ref1 + c[0] - c[1] * ref2, c[1])
    return links


def _resolve(joint: int, links: dict[int, tuple[int, float, float]], unsupported: list[str],
             names: dict[int, str]) -> tuple[int, float, float]:
    """(root driver or −1, a, c) with q_joint = a + c θ_root, following chains of couplings."""
    a, c, current, seen = 0.0, 1.0, joint, {joint}
    while current in links:
        driver, offset, ratio = links[current]
        a, c = a + c * offset, c * ratio
        if driver < 0:
            return -1, a, 0.0
        if driver in seen:
            unsupported.append(f"couplings of joint {names[joint]!r} form a cycle")
            return joint, 0.0, 1.0
        seen.add(driver)
        current = driver
    return current, a, c


def _bounds(joints: list[JointInfo], coordinates: list[str], unsupported: list[str]
            ) -> tuple[Array, Array, list[tuple[str, str]]]:
    """Bounds on θ from every joint range through q = a + c θ (see the module docstring)."""
    lower, upper = np.full(len(coordinates), -np.inf), np.full(len(coordinates), np.inf)
    sources = [["", ""] for _ in coordinates]
    for joint in joints:
        if joint.range is None:
            continue
        lo, hi = joint.range
        if joint.driver not in coordinates:  # fixed by a coupling to a constant
            if not lo <= joint.offset <= hi:
                unsupported.append(f"joint {joint.name!r} is held at {joint.offset:g}, outside its range [{lo:g}, {hi:g}]")
            continue
        i = coordinates.index(joint.driver)
        first, second = (lo - joint.offset) / joint.ratio, (hi - joint.offset) / joint.ratio
        low, high = min(first, second), max(first, second)
        if low > lower[i]:
            lower[i], sources[i][0] = low, joint.name
        if high < upper[i]:
            upper[i], sources[i][1] = high, joint.name
    for i, name in enumerate(coordinates):
        if lower[i] > upper[i]:
            unsupported.append(f"the ranges of the joints coupled to {name!r} do not overlap")
    return lower, upper, [(low, high) for low, high in sources]


def _geoms(model: Any, moving: set[int], notes: list[str]) -> list[CollisionGeom]:
    """The collision geoms (contype or conaffinity set): "link" on a body below a joint, else "palm"."""
    import mujoco

    found = []
    for g in range(model.ngeom):
        if not (int(model.geom_contype[g]) or int(model.geom_conaffinity[g])):
            continue
        shape = _GEOM_NAMES.get(int(model.geom_type[g]), "unknown")
        body = int(model.geom_bodyid[g])
        body_name = _name(model, mujoco.mjtObj.mjOBJ_BODY, body, "body")
        # Unnamed geoms (URDF's always are) are named by their body, for readable row labels.
        name = _mj_name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"{body_name}.{shape}{g}"
        if shape in ("plane", "hfield", "sdf", "unknown"):
            notes.append(f"{shape} geom {name!r} is not a hand body and is ignored")
            continue
        found.append(CollisionGeom(g, name, shape, body, body_name, "link" if body in moving else "palm"))
    return found


def _moving_bodies(model: Any, joint_ids: set[int]) -> set[int]:
    """Bodies that some hinge/slide joint moves (the joint's body and everything below it)."""
    moving: set[int] = set()
    for body in range(1, model.nbody):
        current = body
        while current > 0:
            start, count = int(model.body_jntadr[current]), int(model.body_jntnum[current])
            if any(j in joint_ids for j in range(start, start + count)):
                moving.add(body)
                break
            current = int(model.body_parentid[current])
    return moving


def describe_model(model: Any, fixed: dict[str, float] | None = None) -> ModelDescription:
    """Joints, couplings, bounds and collision geoms of a compiled ``mujoco.MjModel``.

    ``fixed`` locks joints at values (q_j = value, a coupling to a constant): the joints
    coupled to a locked one follow it.
    """
    unsupported: list[str] = []
    notes: list[str] = []
    rows = _joint_rows(model, unsupported, notes)
    names = {j: name for j, name, _ in rows}
    links = _joint_equalities(model, names, unsupported, notes)
    by_name = {name: j for j, name in names.items()}
    for name, value in (fixed or {}).items():
        if name not in by_name:
            unsupported.append(f"fixed joint {name!r} is not a hinge or slide joint of the model")
        elif by_name[name] in links:
            unsupported.append(f"joint {name!r} is coupled to another joint and cannot be fixed on its own")
        else:
            links[by_name[name]] = (-1, float(value), 0.0)
    resolved = {j: _resolve(j, links, unsupported, names) for j, _, _ in rows}
    coordinates = [name for j, name, _ in rows if resolved[j][0] == j]
    joints = []
    for j, name, kind in rows:
        driver, offset, ratio = resolved[j]
        limited = bool(model.jnt_limited[j])
        joints.append(JointInfo(name, j, int(model.jnt_dofadr[j]), int(model.jnt_qposadr[j]), kind,
                                (float(model.jnt_range[j, 0]), float(model.jnt_range[j, 1])) if limited else None,
                                names[driver] if driver >= 0 else "", ratio, offset))
    coupling = np.zeros((len(joints), len(coordinates)))
    for row, joint in enumerate(joints):
        if joint.driver in coordinates:
            coupling[row, coordinates.index(joint.driver)] = joint.ratio
    lower, upper, sources = _bounds(joints, coordinates, unsupported)
    geoms = _geoms(model, _moving_bodies(model, set(names)), notes)
    return ModelDescription(joints, coordinates, coupling, np.array([j.offset for j in joints]), lower, upper,
                            sources, geoms, unsupported, notes)
