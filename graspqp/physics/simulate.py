"""The protocol's phases on a built model: start check, squeeze and settle, disturbances.

See :mod:`graspqp.physics.settings` for the protocol. Drift is measured at the object's
centre of mass: position ‖x(t) − x₀‖ and rotation angle 2 acos |⟨q(t), q₀⟩| between unit
quaternions, each against the pose the phase started from. A fingertip "touches" when its
contacts with the object carry a normal force above :data:`TOUCH_FRACTION` · F.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .deps import import_mujoco
from .model import SimModel, start_penetration
from .results import DisturbanceOutcome, SettleOutcome
from .settings import GRAVITY, ProtocolSettings

__all__ = ["TOUCH_FRACTION", "Simulation", "disturbance_wrench"]

#: A fingertip touches the object when its normal force exceeds this fraction of its grip F.
TOUCH_FRACTION = 0.01


def disturbance_wrench(name: str, settings: ProtocolSettings, length: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(force, torque) of a disturbance such as "+fx" or "-tz".

    |force| = F_d = force_factor · m · g; |torque| = F_d · torque_arm · L.
    """
    magnitude = settings.force_factor * settings.mass * GRAVITY
    direction = np.zeros(3)
    direction["xyz".index(name[2])] = 1.0 if name[0] == "+" else -1.0
    if name[1] == "f":
        return magnitude * direction, np.zeros(3)
    return np.zeros(3), magnitude * settings.torque_arm * length * direction


class Simulation:
    """One grasp's MjData, stepped through the protocol's phases."""

    def __init__(self, sim: SimModel, settings: ProtocolSettings) -> None:
        self.mujoco = import_mujoco()
        self.sim = sim
        self.settings = settings
        self.data = self.mujoco.MjData(sim.model)
        self.timestep = float(sim.model.opt.timestep)
        self.limit = settings.drift_limit(sim.length)
        self.check_steps = max(1, round(settings.check_interval / self.timestep))
        self._state_kind = self.mujoco.mjtState.mjSTATE_INTEGRATION | self.mujoco.mjtState.mjSTATE_WARMSTART
        self._settled: NDArray[np.float64] | None = None

    # ------------------------------------------------------------------ measurements

    def pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(centre of mass (3,), orientation quaternion (4,)) of the object."""
        body = self.sim.object_body
        return self.data.xipos[body].copy(), self.data.xquat[body].copy()

    def drift(self, reference: tuple[NDArray[np.float64], NDArray[np.float64]]) -> tuple[float, float]:
        """(position drift m, rotation drift degrees) from ``reference``."""
        position, quaternion = self.pose()
        cosine = min(1.0, abs(float(np.dot(quaternion, reference[1]))))
        return float(np.linalg.norm(position - reference[0])), math.degrees(2.0 * math.acos(cosine))

    def normal_forces(self) -> NDArray[np.float64]:
        """(k,) each fingertip's total normal force on the object (N)."""
        forces = np.zeros(self.sim.finger_geoms.shape[0])
        row_of = {int(geom): row for row, geom in enumerate(self.sim.finger_geoms)}
        objects = set(self.sim.object_geoms.tolist())
        wrench = np.zeros(6)
        for index in range(self.data.ncon):
            contact = self.data.contact[index]
            g1, g2 = int(contact.geom1), int(contact.geom2)
            finger = row_of.get(g1, row_of.get(g2))
            if finger is None or not (g1 in objects or g2 in objects):
                continue
            self.mujoco.mj_contactForce(self.sim.model, self.data, index, wrench)
            forces[finger] += wrench[0]
        return forces

    def touching(self) -> tuple[bool, ...]:
        threshold = TOUCH_FRACTION * self.sim.grip_force
        return tuple(bool(force > threshold) for force in self.normal_forces())

    def _failure(self, position: float, rotation: float) -> str:
        """"" if the drifts are within the limits (and finite), else the reason."""
        if not (math.isfinite(position) and math.isfinite(rotation)):
            return "unstable"
        if position > self.limit:
            return "drift"
        if rotation > self.settings.max_rotation:
            return "rotation"
        return ""

    def _check(self, reference: tuple[NDArray[np.float64], NDArray[np.float64]],
               worst: tuple[float, float]) -> tuple[tuple[float, float], str]:
        """The largest drifts so far (position, rotation) and the failure reason ("" if none)."""
        now = self.drift(reference)
        worst = (max(worst[0], now[0]), max(worst[1], now[1]))
        return worst, "unstable" if self._unstable() else self._failure(*worst)

    def _unstable(self) -> bool:
        """MuJoCo flagged bad accelerations (it then resets the data: the run is void)."""
        return int(self.data.warning[self.mujoco.mjtWarning.mjWARN_BADQACC].number) > 0

    # ------------------------------------------------------------------ phases

    def squeeze_and_settle(self) -> SettleOutcome:
        """Check the start pose, ramp the servo targets from the start to δ, hold; measure."""
        sim, settings = self.sim, self.settings
        self.data.qpos[sim.finger_qpos] = sim.start
        self.data.ctrl[:] = sim.start
        depth, body = start_penetration(sim, self.data)
        count = sim.finger_geoms.shape[0]
        if depth > settings.max_penetration * sim.length:
            return SettleOutcome(False, "penetration", 0.0, 0.0, (False,) * count, (0.0,) * count, depth, body)
        reference = self.pose()
        squeeze = max(1, round(settings.squeeze / self.timestep))
        total = squeeze + max(1, round(settings.settle / self.timestep))
        worst = (0.0, 0.0)
        reason = ""
        for step in range(total):
            fraction = min(1.0, (step + 1) / squeeze)
            self.data.ctrl[:] = sim.start + fraction * (sim.target - sim.start)
            self.mujoco.mj_step(sim.model, self.data)
            if (step + 1) % self.check_steps == 0 or step + 1 == total:
                worst, reason = self._check(reference, worst)
                if reason:
                    break
        touching = self.touching()
        reason = reason or ("" if all(touching) else "lost_contact")
        forces = tuple(float(f) for f in self.normal_forces())
        if not reason:
            self._settled = np.empty(self.mujoco.mj_stateSize(sim.model, self._state_kind))
            self.mujoco.mj_getState(sim.model, self.data, self._settled, self._state_kind)
        return SettleOutcome(not reason, reason, worst[0], worst[1], touching, forces, depth, body)

    def disturb(self, name: str) -> DisturbanceOutcome:
        """Apply one disturbance from the settled state: ramp, hold, stop early once it fails."""
        if self._settled is None:
            raise RuntimeError("disturb() needs a successful squeeze_and_settle() first")
        sim, settings = self.sim, self.settings
        self.mujoco.mj_setState(sim.model, self.data, self._settled, self._state_kind)
        self.mujoco.mj_forward(sim.model, self.data)
        reference = self.pose()
        force, torque = disturbance_wrench(name, settings, sim.length)
        wrench = np.concatenate([force, torque])
        ramp = round(settings.ramp / self.timestep)
        total = ramp + max(1, round(settings.hold / self.timestep))
        applied = self.data.xfrc_applied[sim.object_body]
        worst, reason, step = (0.0, 0.0), "", 0
        while step < total:
            if step < ramp:  # the load changes every step while it ramps
                applied[:] = wrench * ((step + 1) / ramp)
                self.mujoco.mj_step(sim.model, self.data)
                step += 1
            else:  # then it is constant: step in chunks up to the next check
                applied[:] = wrench
                chunk = min(self.check_steps - step % self.check_steps, total - step)
                self.mujoco.mj_step(sim.model, self.data, nstep=chunk)
                step += chunk
            if step % self.check_steps == 0 or step == total:
                worst, reason = self._check(reference, worst)
                if reason:
                    break
        touching = self.touching()
        reason = reason or ("" if all(touching) else "lost_contact")
        return DisturbanceOutcome(
            name, tuple(force.tolist()), tuple(torque.tolist()), not reason, reason,
            worst[0], worst[1], touching, step * self.timestep,
        )
