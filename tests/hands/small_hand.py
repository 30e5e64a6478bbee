"""One small two-finger hand written twice, as URDF and as MJCF, for the model-hand tests.

Palm box (0.08 x 0.04 x 0.02 m); two fingers at x = ±0.03 on the palm's top face, each a
proximal hinge about y (range [-0.6, 1.0] rad, mirrored) and a distal hinge that mimics it
(q_distal = 0.1 + 0.5 q_proximal, range [0, 1.5]); proximal links 0.05 m, distal 0.04 m to
the fingertip frame ``tip1``/``tip2``.
"""

from __future__ import annotations

from pathlib import Path

_INERTIA = '<inertial><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>'


def _urdf_finger(i: int, x: float, sign: int) -> str:
    return f"""
  <link name="prox{i}">{_INERTIA}<collision><origin xyz="0 0 0.025"/><geometry><box size="0.012 0.012 0.04"/></geometry></collision></link>
  <link name="dist{i}">{_INERTIA}<collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.005" length="0.02"/></geometry></collision></link>
  <link name="tip{i}"/>
  <joint name="j{i}a" type="revolute"><parent link="palm"/><child link="prox{i}"/><origin xyz="{x} 0 0.01"/>
    <axis xyz="0 {sign} 0"/><limit lower="-0.6" upper="1.0" effort="1" velocity="1"/></joint>
  <joint name="j{i}b" type="revolute"><parent link="prox{i}"/><child link="dist{i}"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 {sign} 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/>
    <mimic joint="j{i}a" multiplier="0.5" offset="0.1"/></joint>
  <joint name="t{i}" type="fixed"><parent link="dist{i}"/><child link="tip{i}"/><origin xyz="0 0 0.04"/></joint>"""


URDF = f"""<robot name="small_hand">
  <link name="palm">{_INERTIA}<collision><geometry><box size="0.08 0.04 0.02"/></geometry></collision></link>
  {_urdf_finger(1, -0.03, 1)}{_urdf_finger(2, 0.03, -1)}
</robot>
"""


def _mjcf_finger(i: int, x: float, sign: int) -> str:
    return f"""
      <body name="prox{i}" pos="{x} 0 0.01">
        <joint name="j{i}a" axis="0 {sign} 0" range="-0.6 1.0"/>
        <geom type="box" size="0.006 0.006 0.02" pos="0 0 0.025" mass="0.05"/>
        <body name="dist{i}" pos="0 0 0.05">
          <joint name="j{i}b" axis="0 {sign} 0" range="0 1.5"/>
          <geom type="cylinder" size="0.005 0.01" pos="0 0 0.015" mass="0.05"/>
          <body name="tip{i}" pos="0 0 0.04"><site name="site{i}" type="sphere" size="0.008"/></body>
        </body>
      </body>"""


MJCF = f"""<mujoco model="small_hand">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.04 0.02 0.01" mass="0.2"/>
      {_mjcf_finger(1, -0.03, 1)}{_mjcf_finger(2, 0.03, -1)}
    </body>
  </worldbody>
  <equality>
    <joint joint1="j1b" joint2="j1a" polycoef="0.1 0.5 0 0 0"/>
    <joint joint1="j2b" joint2="j2a" polycoef="0.1 0.5 0 0 0"/>
  </equality>
</mujoco>
"""


def write(folder: Path) -> tuple[Path, Path]:
    """(urdf path, mjcf path) of the small hand, written in ``folder``."""
    urdf, mjcf = folder / "small_hand.urdf", folder / "small_hand.xml"
    urdf.write_text(URDF)
    mjcf.write_text(MJCF)
    return urdf, mjcf
