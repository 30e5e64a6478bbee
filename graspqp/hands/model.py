"""A hand from an MJCF or URDF model: floating wrist + the model's joints, through MuJoCo.

Configuration q = (p, r, θ): wrist position p (3), rotation vector r of the wrist rotation
R (3), and the model's independent joint coordinates θ (couplings reduced away, see
:mod:`graspqp.hands.model_description`). Steps are integrated on the manifold
(:mod:`graspqp.hands.wrist`): p ← p + v, R ← exp([ω]×) R, θ ← θ + Δθ, so θ's bounds (the
joint ranges, coupled joints' included) are exact linear rows.

Contacts are named sites, geoms or bodies, or groups of them acting as one virtual finger
(:mod:`graspqp.hands.model_fingertips`). A contact's Jacobian is

    J_c = [I, −[x_c − p]×, R J_h,c],

J_h,c the (mean) hand-frame fingertip Jacobian from MuJoCo's ``mj_jac``
(:mod:`graspqp.hands.mujoco_kinematics`).

Collision bodies: every collision geom of the model (contype or conaffinity set) except the
fingertip geoms; spheres stay spheres, every other shape (box, capsule, cylinder,
ellipsoid, mesh) becomes the box of MuJoCo's geom-frame bounding box (``geom_aabb``), which
contains the geom, so a box kept clear keeps the geom clear. Geoms on bodies no joint moves
are the "palm", the others "links"; each real fingertip is a "fingertip" sphere of radius ρ.
"""

from __future__ import annotations

import itertools
import warnings
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._linalg import cross
from .._validate import as_vector
from ..errors import GraspQPWarning, HandModelError, InvalidInputError, UnknownNameError
from ..geometry.rotation import log_so3, rotation_matrix
from .base import Body, Hand
from .model_description import ModelDescription, describe_model
from .model_fingertips import FingertipPoint, resolve_fingertips
from .mujoco_kinematics import ModelKinematics
from .mujoco_loading import load_model
from .wrist import WRIST_DOF, wrist_difference, wrist_integrate, wrist_point_jacobian

__all__ = ["ModelHand"]

Array = NDArray[np.float64]

WRIST_NAMES = ("wrist.x", "wrist.y", "wrist.z", "wrist.rx", "wrist.ry", "wrist.rz")


class ModelHand(Hand):
    """A hand loaded from an MJCF/URDF file (or a compiled ``mujoco.MjModel``).

    Args:
        model: path of an MJCF (.xml) or URDF (.urdf) file, or a ``mujoco.MjModel``.
        fingertips: one name per contact (site, geom or body), or a sequence of names for a
            virtual finger; a comma-separated string is split.
        fingertip_radius: ρ (m); default the common radius of sphere fingertip sites/geoms.
        strict: refuse a model with anything that cannot be modelled (a nonlinear or
            non-joint equality, a ball joint...); with False, warn loudly and go on without it.
        name: used in :meth:`describe` (default the file name).
        fixed_joints: joints locked at values (radians or metres), by name; joints coupled to
            a locked joint follow it.
        aperture_range: (a_min, a_max) of the contacts' spread that the starts and the
            aperture limit use; "closing" for (2ρ + 5 mm, the widest opening of the closing
            path) on a two-contact hand; default None: only the joint limits bound it.
        closing: (θ_open, θ_closed): the joint path that :meth:`from_contacts` searches
            (default: from the lower to the upper bounds, infinite ones replaced by 0).

    Raises:
        HandModelError: the file does not load, an unknown fingertip, fewer than two
            contacts, an unsupported coupling or joint (strict).
        HandsNotAvailable: MuJoCo is not installed.
    """

    def __init__(self, model: str | Path | Any, fingertips: Sequence[str | Sequence[str]] | str,
                 fingertip_radius: float | None = None, *, strict: bool = True, name: str | None = None,
                 fixed_joints: dict[str, float] | None = None, aperture_range: tuple[float, float] | str | None = None,
                 closing: tuple[ArrayLike, ArrayLike] | None = None) -> None:
        if isinstance(model, (str, Path)):
            label = str(model)
            compiled = load_model(model)
            self.name = name or Path(model).name
        elif type(model).__name__ == "MjModel":  # by name: mujoco is imported only when a file is loaded
            label, compiled, self.name = name or "model", model, name or "model"
        else:
            raise InvalidInputError("model must be the path of an MJCF or URDF file or a mujoco.MjModel, "
                                    f"got {type(model).__name__}", "model")
        self.description: ModelDescription = describe_model(compiled, fixed_joints)
        for problem in self.description.unsupported:
            if strict:
                raise HandModelError(label, f"cannot model {problem} (strict=False to go on without it)")
            warnings.warn(f"hand model {label}: NOT MODELLED: {problem}", GraspQPWarning, stacklevel=2)
        self.contacts, radius = resolve_fingertips(compiled, fingertips, fingertip_radius, label)
        self.fingertip_radius = radius
        self.kinematics = ModelKinematics(compiled, self.description)
        self.model = compiled
        self.contact_count = len(self.contacts)
        joints = self.description.coordinates
        self.dof = WRIST_DOF + len(joints)
        self.coordinate_names = WRIST_NAMES + tuple(joints)
        kinds = {joint.name: joint.kind for joint in self.description.joints}
        self._kinds = ("length",) * 3 + ("angle",) * 3 + tuple(
            "angle" if kinds[j] == "hinge" else "length" for j in joints)
        fingertip_geoms = {point.geom for group in self.contacts for point in group}
        self._geoms = [geom for geom in self.description.geoms if geom.index not in fingertip_geoms]
        self._body_of = {geom.name: geom.body for geom in self._geoms}
        self._body_of.update({f"fingertip_{p.name}": p.body for group in self.contacts for p in group})
        tips = [point for group in self.contacts for point in group]
        self._tip_bodies = np.array([point.body for point in tips], dtype=np.int64)
        self._tip_local = np.array([point.local for point in tips], dtype=np.float64)
        #: (k, f) the mean over each contact's real fingertips.
        self._grouping = np.zeros((self.contact_count, len(tips)))
        column = 0
        for row, group in enumerate(self.contacts):
            self._grouping[row, column:column + len(group)] = 1.0 / len(group)
            column += len(group)
        self._geom_ids = np.array([geom.index for geom in self._geoms], dtype=np.int64)
        self._geom_spheres = np.array([geom.shape == "sphere" for geom in self._geoms])
        self._cache: dict[str, Any] = {}
        reach = self._reach()
        self._metric = np.array([1.0 if kind == "length" else reach**2 for kind in self._kinds])
        self._pose_key: bytes | None = None
        low, high = self.description.lower, self.description.upper
        self._closing = (np.where(np.isfinite(low), low, 0.0), np.where(np.isfinite(high), high, 0.0)) if closing is None \
            else (as_vector(closing[0], "closing", len(low)), as_vector(closing[1], "closing", len(low)))
        self._aperture_range = self._check_aperture_range(aperture_range, label)

    # ------------------------------------------------------------------ configuration helpers

    def home_joints(self) -> Array:
        """θ of the model's first keyframe if it has one, else 0 clipped into the bounds."""
        if self.model.nkey:
            values = np.array(self.model.key_qpos[0], dtype=np.float64)
            driver = [next(j for j in self.description.joints if j.name == name) for name in self.description.coordinates]
            theta = np.array([values[joint.qpos] for joint in driver])
        else:
            theta = np.zeros(self.dof - WRIST_DOF)
        low, high = self.description.lower, self.description.upper
        return np.minimum(np.maximum(theta, low), high)

    def configuration(self, position: ArrayLike = (0.0, 0.0, 0.0), rotation: ArrayLike = (0.0, 0.0, 0.0),
                      joints: ArrayLike | None = None) -> Array:
        """q from a wrist position (3,), a rotation matrix (3, 3) or vector (3,), and θ (default :meth:`home_joints`)."""
        p = as_vector(position, "position", 3)
        rot = np.asarray(rotation, dtype=np.float64)
        vector = log_so3(rot) if rot.shape == (3, 3) else as_vector(rot, "rotation", 3)
        theta = self.home_joints() if joints is None else as_vector(joints, "joints", self.dof - WRIST_DOF)
        return np.concatenate([p, vector, theta])

    def _check_aperture_range(self, given: tuple[float, float] | str | None, label: str) -> tuple[float, float] | None:
        if given is None:
            return None
        if isinstance(given, str):
            if given != "closing" or self.contact_count != 2:
                raise HandModelError(label, f'aperture_range="closing" needs a two-contact hand (got {given!r})')
            from .model_placement import aperture_along_path

            return (2.0 * self.fingertip_radius + 0.005, float(aperture_along_path(self)[1].max()))
        low, high = (float(v) for v in given)
        if not (np.isfinite(low) and np.isfinite(high) and 0.0 <= low < high):
            raise InvalidInputError(f"aperture_range needs 0 <= a_min < a_max, got {given!r}", "aperture_range")
        return low, high

    @property
    def closing_path(self) -> tuple[Array, Array]:
        """(θ_open, θ_closed): the joint path that :meth:`from_contacts` searches."""
        return self._closing[0].copy(), self._closing[1].copy()

    def from_contacts(self, point1: ArrayLike, point2: ArrayLike, approach: ArrayLike = (0.0, 0.0, -1.0)) -> Array:
        """A two-contact hand's configuration with contact centres at ``point1`` and ``point2``
        (:mod:`graspqp.hands.model_placement`): joints on the closing path, the hand's z axis
        along ``approach`` (its part orthogonal to the contact line).

        Raises:
            InvalidInputError: not a two-contact hand, coincident points, a distance the
                closing path does not reach, an approach along the contact line.
        """
        from .model_placement import joints_for_aperture, two_contact_pose

        if self.contact_count != 2:
            raise InvalidInputError(f"from_contacts() places two contacts; this hand has {self.contact_count}", "point2")
        p1, p2 = as_vector(point1, "point1", 3), as_vector(point2, "point2", 3)
        distance = float(np.linalg.norm(p2 - p1))
        theta = joints_for_aperture(self, distance) if distance > 0 else None
        if theta is None:
            raise InvalidInputError(f"the contacts cannot be {distance:.4g} m apart on the hand's closing path", "point2")
        return two_contact_pose(self, theta, p1, p2, as_vector(approach, "approach", 3))

    def _pose(self, q: Array) -> tuple[Array, Array]:
        """(p, R) of a (n,) configuration, with the model posed at its θ (cached)."""
        key = q.tobytes()
        if key != self._pose_key:
            self._wrist = (q[0:3].copy(), rotation_matrix(q[3:6]))
            self.kinematics.update(np.ascontiguousarray(q[WRIST_DOF:]))
            self._pose_key = key
            self._cache = {}  # what was derived from the previous pose
        return self._wrist

    def _local_tips(self) -> Array:
        """(f, 3) hand-frame real fingertip centres at the current pose (cached)."""
        tips = self._cache.get("tips")
        if tips is None:
            data = self.kinematics.data
            axes = data.xmat[self._tip_bodies].reshape(-1, 3, 3)
            tips = self._cache["tips"] = data.xpos[self._tip_bodies] + np.einsum("fij,fj->fi", axes, self._tip_local)
        return tips

    def _reach(self) -> float:
        """Largest fingertip distance from the hand origin at home (weights rotations and hinges)."""
        q = self.configuration()
        self._pose_key = None
        self._pose(q)
        points = [self.kinematics.point(p.body, p.local) for group in self.contacts for p in group]
        return max(0.01, max(float(np.linalg.norm(x)) for x in points))

    # ------------------------------------------------------------------ kinematics

    def _contacts_one(self, q: Array) -> Array:
        p, R = self._pose(q)
        return p + (self._grouping @ self._local_tips()) @ R.T

    def fingertips(self, q: ArrayLike) -> Array:
        array = self.check_configuration(q)
        if array.ndim == 1:
            return self._contacts_one(array)
        return np.array([self._contacts_one(row) for row in array])

    def real_fingertips(self, q: ArrayLike) -> Array:
        """(f, 3) every real fingertip centre (a virtual finger's members one by one)."""
        p, R = self._pose(self._one(q, "real_fingertips"))
        return p + self._local_tips() @ R.T

    def jacobian(self, q: ArrayLike) -> Array:
        """(3k, n) rows (x₁, y₁, z₁, …): J_c = [I, −[x_c − p]×, R J_h,c] (module docstring)."""
        return self.jacobian_unchecked(self._one(q, "jacobian"))

    def jacobian_unchecked(self, q: Array) -> Array:
        p, R = self._pose(q)
        J = self._cache.get("jacobian")
        if J is None:
            tips = self._local_tips()
            local = np.array([self.kinematics.point_jacobian(b, x) for b, x in zip(self._tip_bodies.tolist(), tips)])
            contacts = self._grouping @ tips
            grouped = np.einsum("cf,fij->cij", self._grouping, local)
            J = self._cache["jacobian"] = np.vstack([wrist_point_jacobian(p, R, p + R @ x, Jh)
                                                     for x, Jh in zip(contacts, grouped)])
        return J.copy()

    def null_space_unchecked(self, q: Array) -> Array:
        """The default SVD basis (:meth:`Hand.null_space`) from the cached Jacobian."""
        _, singular, vt = np.linalg.svd(self.jacobian_unchecked(q))
        rank = int(np.sum(singular > 1e-10 * max(1.0, float(singular[0]) if singular.size else 1.0)))
        return vt[rank:].T.copy()

    def null_space(self, q: ArrayLike) -> Array:
        return self.null_space_unchecked(self._one(q, "null_space"))

    def integrate(self, q: ArrayLike, dq: ArrayLike) -> Array:
        return wrist_integrate(self.check_configuration(q), self.check_step(dq))

    def integrate_unchecked(self, q: Array, dq: Array) -> Array:
        return wrist_integrate(q, dq)

    def difference(self, q1: ArrayLike, q0: ArrayLike) -> Array:
        return wrist_difference(self.check_configuration(q1, "q1"), self.check_configuration(q0, "q0"))

    def _one(self, q: ArrayLike, what: str) -> Array:
        array = self.check_configuration(q)
        if array.ndim != 1:
            raise InvalidInputError(f"{what}() takes one configuration ({self.dof},)", "q")
        return array

    # ------------------------------------------------------------------ bounds

    @property
    def lower(self) -> Array:
        """The wrist unbounded, then θ's lower bounds from the joint ranges (:class:`ModelDescription`)."""
        return np.concatenate([np.full(WRIST_DOF, -np.inf), self.description.lower])

    @property
    def upper(self) -> Array:
        """The wrist unbounded, then θ's upper bounds from the joint ranges."""
        return np.concatenate([np.full(WRIST_DOF, np.inf), self.description.upper])

    def coordinates(self, q: ArrayLike) -> Array:
        """(p, 0, 0, 0, θ): positions and joints add exactly; rotations are unbounded."""
        values = self.check_configuration(q).copy()
        values[..., 3:6] = 0.0
        return values

    @property
    def coordinate_kinds(self) -> tuple[str, ...]:
        return self._kinds

    @property
    def step_metric(self) -> Array:
        """1 per length; ℓ² per angle, ℓ the hand's reach (its farthest fingertip at home)."""
        return self._metric.copy()

    def joint_values(self, q: ArrayLike) -> dict[str, float]:
        """Every model joint's value (coupled ones included) at q, by name."""
        theta = self.check_configuration(q)[..., WRIST_DOF:]
        values = self.kinematics.joint_values(theta)
        return {joint.name: float(v) for joint, v in zip(self.description.joints, values)}

    # ------------------------------------------------------------------ aperture

    @property
    def aperture_range(self) -> tuple[float, float] | None:
        return self._aperture_range

    def aperture(self, q: ArrayLike) -> float:
        """a(q) = max over contact pairs of ‖x_i − x_j‖ (no limit: the joints bound it)."""
        x = self.fingertips(self._one(q, "aperture"))
        return max(float(np.linalg.norm(x[i] - x[j])) for i, j in itertools.combinations(range(len(x)), 2))

    def aperture_gradient(self, q: ArrayLike) -> Array:
        array = self._one(q, "aperture_gradient")
        x, J = self.fingertips(array), self.jacobian_unchecked(array)
        i, j = max(itertools.combinations(range(len(x)), 2), key=lambda ij: float(np.linalg.norm(x[ij[0]] - x[ij[1]])))
        u = (x[i] - x[j]) / max(float(np.linalg.norm(x[i] - x[j])), 1e-12)
        return u @ (J[3 * i:3 * i + 3] - J[3 * j:3 * j + 3])

    # ------------------------------------------------------------------ bodies

    @property
    def body_names(self) -> tuple[str, ...]:
        return tuple(self._body_of)

    def bodies(self, q: ArrayLike, include_fingertips: bool = False) -> tuple[Body, ...]:
        p, R = self._pose(self._one(q, "bodies"))
        key = "bodies+tips" if include_fingertips else "bodies"
        found = self._cache.get(key)
        if found is None:
            found = self._cache[key] = self._posed_bodies(p, R, include_fingertips)
        return found

    def _posed_bodies(self, p: Array, R: Array, include_fingertips: bool) -> tuple[Body, ...]:
        """The bodies of the module docstring at wrist (p, R) and the current joints."""
        data, model = self.kinematics.data, self.model
        ids = self._geom_ids
        axes = data.geom_xmat[ids].reshape(-1, 3, 3)
        box = model.geom_aabb[ids]
        centres = data.geom_xpos[ids] + np.where(self._geom_spheres[:, None], 0.0,
                                                 np.einsum("gij,gj->gi", axes, box[:, 0:3]))
        rotations = np.einsum("ij,gjk->gik", R, axes)
        translations = p + centres @ R.T
        found = []
        for i, geom in enumerate(self._geoms):
            if self._geom_spheres[i]:
                found.append(Body(geom.name, geom.kind, "sphere", model.geom_size[geom.index, 0:1].copy(), rotations[i],
                                  translations[i]))
            else:
                found.append(Body(geom.name, geom.kind, "box", 2.0 * box[i, 3:6], rotations[i], translations[i]))
        if include_fingertips:
            size = np.array([self.fingertip_radius])
            world = p + self._local_tips() @ R.T
            names = [point.name for group in self.contacts for point in group]
            found += [Body(f"fingertip_{name}", "fingertip", "sphere", size, R, x) for name, x in zip(names, world)]
        return tuple(found)

    def point_jacobian(self, q: ArrayLike, body: str, point: ArrayLike) -> Array:
        """(3, n) [I, −[w − p]×, R J_h(w_h)] of a world point w moving with the named body."""
        array = self._one(q, "point_jacobian")
        if body not in self._body_of:
            raise UnknownNameError("body", body, self.body_names)
        return self._point_jacobian(array, body, as_vector(point, "point", 3))

    def _point_jacobian(self, q: Array, body: str, point: Array) -> Array:
        p, R = self._pose(q)
        local = R.T @ (point - p)
        return wrist_point_jacobian(p, R, point, self.kinematics.point_jacobian(self._body_of[body], local))

    def point_gradient(self, q: ArrayLike, body: str, point: ArrayLike, direction: ArrayLike) -> Array:
        return np.asarray(direction, dtype=np.float64) @ self._point_jacobian(
            np.asarray(q, dtype=np.float64), body, np.asarray(point, dtype=np.float64))

    def point_gradients(self, q: ArrayLike, bodies: Sequence[str], points: ArrayLike, directions: ArrayLike) -> Array:
        """(m, n) rows (nᵢ, (wᵢ − p) × nᵢ, (Rᵀnᵢ)ᵀ J_h(wᵢ)) for m body points at once, the joints'
        part from their screws (:meth:`ModelKinematics.directional_jacobians`)."""
        p, R = self._pose(np.asarray(q, dtype=np.float64))
        n = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        w = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        ids = np.array([self._body_of[body] for body in bodies], dtype=np.int64)
        rows = np.empty((n.shape[0], self.dof))
        rows[:, 0:3] = n
        rows[:, 3:6] = cross(w - p, n)
        rows[:, 6:] = self.kinematics.directional_jacobians(ids, (w - p) @ R, n @ R)
        return rows

    def describe(self) -> str:
        groups = ["+".join(f.name for f in group) for group in self.contacts]
        return (f"ModelHand({self.name}, dof={self.dof}, joints={len(self.description.joints)}, "
                f"contacts={groups}, rho={self.fingertip_radius:g})")

    def fingertip_points(self) -> list[list[FingertipPoint]]:
        """The contacts as groups of real fingertips (see :mod:`graspqp.hands.model_fingertips`)."""
        return [list(group) for group in self.contacts]
