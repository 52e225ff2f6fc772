<!--
  Bioloid-like quadruped for stepover_suite (Silva, Matos & Santos 2014).

  Trunk 20 x 12 x 5 cm, 1.2 kg; four legs LF, RF, LH, RH, each with hip roll (held at 0
  by the controllers), hip pitch (the "hip swing" joint the CPG drives) and knee.
  Thigh and shank are 8 cm capsules that do not collide; only the 2 x 2.5 x 1 cm box paw
  (and the trunk, for falls) collides. Total mass 1.80 kg.

  Conventions:
  - x forward, y left, z up. Pitch and knee axes are 0 -1 0, so a positive hip angle
    swings the paw forward.
  - Each shank has a built-in 50 degree bend: fore knees point back, hind knees forward.
    Standing pose: hip pitch -25 deg (fore) / +25 deg (hind), knees 0, paws below hips,
    hip height 15.5 cm. Knee flexion is positive on fore knees, negative on hind knees.
  - Position actuators: kp 10 N m/rad, kv 0.24 N m s/rad, force limit 1.5 N m (a
    Dynamixel AX-12). Each joint class holds the joint range and the actuator ctrlrange
    together.
  - Each paw has touch sites: sole (ground contact), fore side and back side
    (collisions), and underside. Sole covers the bottom 1.5 mm of the paw box including
    its edges, so contacts with the floor never register on the fore/back sites. The
    underside site covers the middle of the bottom (|x| < 7.5 mm), where the flat floor
    never touches a box paw (it touches its corners): a contact there is something
    under the paw, i.e. a paw set down on the obstacle. It belongs to the back-side
    sensor (`paw_back_touch` = back + underside).
  Every name here is also in stepover_suite/constants.py.
-->
<mujoco model="quadruped">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="quadruped">
      <joint damping="0.02" armature="0.005"/>
      <position kp="10" kv="0.24" forcerange="-1.5 1.5"/>
      <geom contype="0" conaffinity="0" group="2" rgba="0.25 0.3 0.4 1"/>
      <site group="4"/>
      <default class="hip_roll">
        <joint axis="1 0 0" range="-0.5 0.5"/>
        <position ctrlrange="-0.5 0.5"/>
      </default>
      <default class="hip_pitch">
        <joint axis="0 -1 0" range="-1.2 1.2"/>
        <position ctrlrange="-1.2 1.2"/>
      </default>
      <default class="knee_fore">
        <joint axis="0 -1 0" range="-0.35 1.4"/>
        <position ctrlrange="-0.35 1.4"/>
      </default>
      <default class="knee_hind">
        <joint axis="0 -1 0" range="-1.4 0.35"/>
        <position ctrlrange="-1.4 0.35"/>
      </default>
      <default class="hip_visual">
        <geom type="cylinder" size="0.012 0.008" zaxis="0 1 0" mass="0.01"/>
      </default>
      <default class="limb">
        <geom type="capsule" size="0.008" mass="0.055"/>
      </default>
      <default class="paw">
        <geom type="box" size="0.01 0.0125 0.005" pos="0 0 -0.005" mass="0.03"
              contype="2" conaffinity="1" condim="3" friction="1 0.02 0.001" group="1"
              rgba="0.8 0.45 0.2 1"/>
      </default>
      <default class="sole">
        <site type="box" size="0.013 0.015 0.00275" pos="0 0 -0.01125" rgba="0 1 0 0.4"/>
      </default>
      <default class="fore_side">
        <site type="box" size="0.00225 0.015 0.00575" pos="0.01075 0 -0.00275" rgba="1 0 0 0.4"/>
      </default>
      <default class="back_side">
        <site type="box" size="0.00225 0.015 0.00575" pos="-0.01075 0 -0.00275" rgba="0 0 1 0.4"/>
      </default>
      <default class="underside">
        <site type="box" size="0.0075 0.015 0.00275" pos="0 0 -0.01125" rgba="0 0 1 0.3"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="trunk" childclass="quadruped">
      <camera name="side" pos="0.12 -0.5 0.42" xyaxes="1 0 0 0 0.643 0.766" mode="trackcom"/>
      <geom name="trunk" type="box" size="0.1 0.06 0.025" mass="1.2" contype="2" conaffinity="1"
            group="1" rgba="0.3 0.35 0.5 1"/>
      <site name="imu" pos="0 0 0"/>
      <site name="ir_mount" pos="0.1 -0.075 0.02"/>
      <body name="LF_hip" pos="0.08 0.075 0">
        <joint name="LF_hip_roll" class="hip_roll"/>
        <joint name="LF_hip_pitch" class="hip_pitch"/>
        <geom name="LF_hip" class="hip_visual"/>
        <geom name="LF_thigh" class="limb" fromto="0 0 0 0 0 -0.08"/>
        <body name="LF_shank" pos="0 0 -0.08">
          <joint name="LF_knee" class="knee_fore"/>
          <geom name="LF_shank" class="limb" fromto="0 0 0 0.06128 0 -0.05142"/>
          <body name="LF_paw" pos="0.06128 0 -0.05142" euler="0 -0.43633 0">
            <geom name="LF_paw" class="paw"/>
            <site name="LF_sole" class="sole"/>
            <site name="LF_fore" class="fore_side"/>
            <site name="LF_back" class="back_side"/>
            <site name="LF_under" class="underside"/>
          </body>
        </body>
      </body>
      <body name="RF_hip" pos="0.08 -0.075 0">
        <joint name="RF_hip_roll" class="hip_roll"/>
        <joint name="RF_hip_pitch" class="hip_pitch"/>
        <geom name="RF_hip" class="hip_visual"/>
        <geom name="RF_thigh" class="limb" fromto="0 0 0 0 0 -0.08"/>
        <body name="RF_shank" pos="0 0 -0.08">
          <joint name="RF_knee" class="knee_fore"/>
          <geom name="RF_shank" class="limb" fromto="0 0 0 0.06128 0 -0.05142"/>
          <body name="RF_paw" pos="0.06128 0 -0.05142" euler="0 -0.43633 0">
            <geom name="RF_paw" class="paw"/>
            <site name="RF_sole" class="sole"/>
            <site name="RF_fore" class="fore_side"/>
            <site name="RF_back" class="back_side"/>
            <site name="RF_under" class="underside"/>
          </body>
        </body>
      </body>
      <body name="LH_hip" pos="-0.08 0.075 0">
        <joint name="LH_hip_roll" class="hip_roll"/>
        <joint name="LH_hip_pitch" class="hip_pitch"/>
        <geom name="LH_hip" class="hip_visual"/>
        <geom name="LH_thigh" class="limb" fromto="0 0 0 0 0 -0.08"/>
        <body name="LH_shank" pos="0 0 -0.08">
          <joint name="LH_knee" class="knee_hind"/>
          <geom name="LH_shank" class="limb" fromto="0 0 0 -0.06128 0 -0.05142"/>
          <body name="LH_paw" pos="-0.06128 0 -0.05142" euler="0 0.43633 0">
            <geom name="LH_paw" class="paw"/>
            <site name="LH_sole" class="sole"/>
            <site name="LH_fore" class="fore_side"/>
            <site name="LH_back" class="back_side"/>
            <site name="LH_under" class="underside"/>
          </body>
        </body>
      </body>
      <body name="RH_hip" pos="-0.08 -0.075 0">
        <joint name="RH_hip_roll" class="hip_roll"/>
        <joint name="RH_hip_pitch" class="hip_pitch"/>
        <geom name="RH_hip" class="hip_visual"/>
        <geom name="RH_thigh" class="limb" fromto="0 0 0 0 0 -0.08"/>
        <body name="RH_shank" pos="0 0 -0.08">
          <joint name="RH_knee" class="knee_hind"/>
          <geom name="RH_shank" class="limb" fromto="0 0 0 -0.06128 0 -0.05142"/>
          <body name="RH_paw" pos="-0.06128 0 -0.05142" euler="0 0.43633 0">
            <geom name="RH_paw" class="paw"/>
            <site name="RH_sole" class="sole"/>
            <site name="RH_fore" class="fore_side"/>
            <site name="RH_back" class="back_side"/>
            <site name="RH_under" class="underside"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="LF_hip_roll" joint="LF_hip_roll" class="hip_roll"/>
    <position name="LF_hip_pitch" joint="LF_hip_pitch" class="hip_pitch"/>
    <position name="LF_knee" joint="LF_knee" class="knee_fore"/>
    <position name="RF_hip_roll" joint="RF_hip_roll" class="hip_roll"/>
    <position name="RF_hip_pitch" joint="RF_hip_pitch" class="hip_pitch"/>
    <position name="RF_knee" joint="RF_knee" class="knee_fore"/>
    <position name="LH_hip_roll" joint="LH_hip_roll" class="hip_roll"/>
    <position name="LH_hip_pitch" joint="LH_hip_pitch" class="hip_pitch"/>
    <position name="LH_knee" joint="LH_knee" class="knee_hind"/>
    <position name="RH_hip_roll" joint="RH_hip_roll" class="hip_roll"/>
    <position name="RH_hip_pitch" joint="RH_hip_pitch" class="hip_pitch"/>
    <position name="RH_knee" joint="RH_knee" class="knee_hind"/>
  </actuator>

  <sensor>
    <touch name="LF_sole_touch" site="LF_sole"/>
    <touch name="RF_sole_touch" site="RF_sole"/>
    <touch name="LH_sole_touch" site="LH_sole"/>
    <touch name="RH_sole_touch" site="RH_sole"/>
    <touch name="LF_fore_touch" site="LF_fore"/>
    <touch name="RF_fore_touch" site="RF_fore"/>
    <touch name="LH_fore_touch" site="LH_fore"/>
    <touch name="RH_fore_touch" site="RH_fore"/>
    <touch name="LF_back_touch" site="LF_back"/>
    <touch name="RF_back_touch" site="RF_back"/>
    <touch name="LH_back_touch" site="LH_back"/>
    <touch name="RH_back_touch" site="RH_back"/>
    <touch name="LF_under_touch" site="LF_under"/>
    <touch name="RF_under_touch" site="RF_under"/>
    <touch name="LH_under_touch" site="LH_under"/>
    <touch name="RH_under_touch" site="RH_under"/>
    <gyro name="gyro" site="imu"/>
    <accelerometer name="accelerometer" site="imu"/>
    <velocimeter name="velocimeter" site="imu"/>
  </sensor>
</mujoco>
