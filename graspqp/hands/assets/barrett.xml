<!--
  A Barrett-like three-finger hand for graspqp, written here (not Barrett's CAD) from the
  published dimensions of the Barrett Technology BH8 series (BH8-262/BH8-282 datasheets and
  the kinematic values of the ROS bhand description):

  * palm: 90 x 90 x 70 mm block; the finger bases sit on its top face (z = 0 of this model);
  * fingers 1 and 2 pivot (spread) about palm-normal axes 50 mm apart (x = -/+25 mm), each with
    a 50 mm knuckle arm; finger 3 is fixed opposite them; the proximal joints of the opposed
    sides are 100 mm apart;
  * spread: 0 to 180 deg, fingers 1 and 2 turned together, symmetrically (one motor);
  * each finger: proximal link 70 mm, distal link 58 mm; proximal joint 0 to 140 deg,
    distal joint coupled to it (TorqueSwitch drive before breakaway) at 48/140, so the
    distal joint reaches its 48 deg limit with the proximal one;
  * fingertips: the rounded distal ends, spheres of radius 12.5 mm (the finger is about
    25 mm wide), centred 12.5 mm inside the distal link's end.

  Collision geoms: the palm block, a knuckle box per spread finger, and per finger a
  proximal box (16 mm square) and a distal box (14 mm square) that ends one fingertip radius
  behind the fingertip centre, so that it stays behind the fingertip sphere in a pad grasp.
  Fingertip sites are named f1_tip, f2_tip, f3_tip. Hand frame: z is the palm normal (the
  approach direction); fingers 1 and 2 are on the -y side, finger 3 on the +y side.
-->
<mujoco model="barrett_like_bh8">
  <compiler angle="radian"/>
  <default>
    <geom contype="1" conaffinity="1" density="1000"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom name="palm" type="box" size="0.045 0.045 0.035" pos="0 0 -0.035"/>
      <body name="f1_knuckle" pos="-0.025 0 0">
        <joint name="f1_spread" type="hinge" axis="0 0 -1" range="0 3.14159"/>
        <geom name="f1_knuckle" type="box" size="0.009 0.03 0.006" pos="0 -0.025 0.006"/>
        <body name="f1_proximal" pos="0 -0.05 0.012">
          <joint name="f1_flex" type="hinge" axis="-1 0 0" range="-0.7 2.44346"/>
          <geom name="f1_proximal" type="box" size="0.008 0.008 0.035" pos="0 0 0.035"/>
          <body name="f1_distal" pos="0 0 0.07">
            <joint name="f1_distal" type="hinge" axis="-1 0 0" range="-0.24 0.837758"/>
            <geom name="f1_distal" type="box" size="0.007 0.007 0.0165" pos="0 0 0.0165"/>
            <site name="f1_tip" type="sphere" size="0.0125" pos="0 0 0.0455"/>
          </body>
        </body>
      </body>
      <body name="f2_knuckle" pos="0.025 0 0">
        <joint name="f2_spread" type="hinge" axis="0 0 1" range="0 3.14159"/>
        <geom name="f2_knuckle" type="box" size="0.009 0.03 0.006" pos="0 -0.025 0.006"/>
        <body name="f2_proximal" pos="0 -0.05 0.012">
          <joint name="f2_flex" type="hinge" axis="-1 0 0" range="-0.7 2.44346"/>
          <geom name="f2_proximal" type="box" size="0.008 0.008 0.035" pos="0 0 0.035"/>
          <body name="f2_distal" pos="0 0 0.07">
            <joint name="f2_distal" type="hinge" axis="-1 0 0" range="-0.24 0.837758"/>
            <geom name="f2_distal" type="box" size="0.007 0.007 0.0165" pos="0 0 0.0165"/>
            <site name="f2_tip" type="sphere" size="0.0125" pos="0 0 0.0455"/>
          </body>
        </body>
      </body>
      <body name="f3_proximal" pos="0 0.05 0.012">
        <joint name="f3_flex" type="hinge" axis="1 0 0" range="-0.7 2.44346"/>
        <geom name="f3_proximal" type="box" size="0.008 0.008 0.035" pos="0 0 0.035"/>
        <body name="f3_distal" pos="0 0 0.07">
          <joint name="f3_distal" type="hinge" axis="1 0 0" range="-0.24 0.837758"/>
          <geom name="f3_distal" type="box" size="0.007 0.007 0.0165" pos="0 0 0.0165"/>
          <site name="f3_tip" type="sphere" size="0.0125" pos="0 0 0.0455"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <!-- One spread motor: finger 2 mirrors finger 1. -->
    <joint joint1="f2_spread" joint2="f1_spread" polycoef="0 1 0 0 0"/>
    <!-- Distal joints follow the proximal ones at 48/140 (TorqueSwitch, before breakaway). -->
    <joint joint1="f1_distal" joint2="f1_flex" polycoef="0 0.342857 0 0 0"/>
    <joint joint1="f2_distal" joint2="f2_flex" polycoef="0 0.342857 0 0 0"/>
    <joint joint1="f3_distal" joint2="f3_flex" polycoef="0 0.342857 0 0 0"/>
  </equality>
  <keyframe>
    <!-- A pre-grasp: spread 0, every finger half flexed. -->
    <key name="pregrasp" qpos="0 0.7 0.24 0 0.7 0.24 0.7 0.24"/>
  </keyframe>
</mujoco>
