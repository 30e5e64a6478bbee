"""Forward kinematics and point Jacobians of a hand model in its own frame, by MuJoCo.

The model's world frame is the hand frame (the floating wrist of :mod:`graspqp.hands.wrist`
poses it in the world). For independent coordinates θ the joints are set to
q = offset + C θ (:mod:`graspqp.hands.model_description`), then ``mj_kinematics`` and
``mj_comPos`` give every body's pose and what ``mj_jac`` needs. The Jacobian of a point w_h
fixed in body b, with respect to θ, is

    J_h = (∂w_h/∂q_joints) C,        ∂w_h/∂q_joints = the joints' columns of mj_jac(w_h, b).

For many points at once (the collision rows) the same Jacobian comes from the joints'
screws, as MuJoCo builds it: a hinge j with world (here: hand-frame) anchor oⱼ and axis aⱼ
moves a point w of a body below it by aⱼ × (w − oⱼ) per radian, a slide by aⱼ, so for
directions n the rows nᵀ J_h are

    nᵀ J_h = [Σⱼ Mᵦⱼ nᵀ(aⱼ × (w − oⱼ))]ⱼ C,        M_bj = 1 if joint j moves body b,

checked against ``mj_jac`` by the tests.

The last θ is cached: a step asks for the same configuration many times.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._linalg import cross
from .model_description import ModelDescription
from .mujoco_loading import import_mujoco

__all__ = ["ModelKinematics"]

Array = NDArray[np.float64]


class ModelKinematics:
    """A compiled model with one ``MjData``, posed by independent coordinates θ.

    Args:
        model: ``mujoco.MjModel``.
        description: its :class:`~graspqp.hands.model_description.ModelDescription`.
    """

    def __init__(self, model: Any, description: ModelDescription) -> None:
        self._mujoco = import_mujoco()
        self.model = model
        self.data = self._mujoco.MjData(model)
        self._qpos = np.array([joint.qpos for joint in description.joints], dtype=np.int64)
        self._dofs = np.array([joint.dof for joint in description.joints], dtype=np.int64)
        self._coupling = description.coupling
        self._offset = description.offset
        self._jacp = np.zeros((3, model.nv))
        self._key: bytes | None = None
        self._joint_ids = np.array([joint.index for joint in description.joints], dtype=np.int64)
        self._hinge = np.array([joint.kind == "hinge" for joint in description.joints])
        self.moves = self._moved_by(model, description)

    @staticmethod
    def _moved_by(model: Any, description: ModelDescription) -> Array:
        """(bodies, joints) M: 1 where the joint moves the body (its own body or an ancestor)."""
        moves = np.zeros((model.nbody, len(description.joints)))
        for column, joint in enumerate(description.joints):
            owner = int(model.jnt_bodyid[joint.index])
            for body in range(model.nbody):
                current = body
                while current > 0 and current != owner:
                    current = int(model.body_parentid[current])
                moves[body, column] = float(current == owner and owner > 0)
        return moves

    def joint_values(self, theta: Array) -> Array:
        """(joints,) q = offset + C θ."""
        return self._offset + self._coupling @ theta

    def update(self, theta: Array) -> None:
        """Pose the model at θ (nothing to do if it already is)."""
        key = theta.tobytes()
        if key == self._key:
            return
        data = self.data
        data.qpos[:] = self.model.qpos0
        data.qpos[self._qpos] = self.joint_values(theta)
        self._mujoco.mj_kinematics(self.model, data)
        self._mujoco.mj_comPos(self.model, data)
        self._key = key

    def body_pose(self, body: int) -> tuple[Array, Array]:
        """(origin (3,), rotation (3, 3)) of a body in the hand frame at the current θ."""
        return self.data.xpos[body].copy(), self.data.xmat[body].reshape(3, 3).copy()

    def geom_pose(self, geom: int) -> tuple[Array, Array]:
        """(centre (3,), rotation (3, 3)) of a geom in the hand frame at the current θ."""
        return self.data.geom_xpos[geom].copy(), self.data.geom_xmat[geom].reshape(3, 3).copy()

    def point(self, body: int, local: Array) -> Array:
        """(3,) hand-frame position of the point ``local`` of body ``body``'s frame."""
        return self.data.xpos[body] + self.data.xmat[body].reshape(3, 3) @ local

    def point_jacobian(self, body: int, point: Array) -> Array:
        """(3, coordinates) ∂w_h/∂θ of the hand-frame point w_h moving with ``body``."""
        self._mujoco.mj_jac(self.model, self.data, self._jacp, None, point, body)
        return self._jacp[:, self._dofs] @ self._coupling

    def directional_jacobians(self, bodies: Array, points: Array, directions: Array) -> Array:
        """(m, coordinates) nᵢᵀ ∂wᵢ/∂θ for m hand-frame points wᵢ of bodies bᵢ (module docstring).

        For a hinge, nᵀ(a × (w − o)) = (w × n)·a − n·(a × o): two (m, 3) x (3, joints)
        products instead of a cross product per (point, joint); for a slide, n·a.
        """
        anchors = self.data.xanchor[self._joint_ids]
        axes = self.data.xaxis[self._joint_ids]
        hinge = cross(points, directions) @ axes.T - directions @ cross(axes, anchors).T
        rates = np.where(self._hinge, hinge, directions @ axes.T) * self.moves[bodies]
        return rates @ self._coupling
