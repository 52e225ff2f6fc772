<!--
  IR range array for stepover_suite: ten rangefinders on a small bracket at the
  quadruped's chest, front-right corner (in front of the right foreleg), as in the
  paper's Fig. 4. Each site's +z axis is its beam. The pitches are set so that, with the
  bracket 17.5 cm above the floor (the standing pose), the floor hits lie on a line
  along the walking direction, 8 to 30 cm ahead of the bracket, evenly spaced (pitches
  65 to 30 deg). Sensor 1 (ir01) is the nearest beam, sensor 10 (ir10) the farthest.
  The paper gives no geometry (its Fig. 6a shows sensor 9 reading 0.40-0.55 m): docs/
  decisions.md, "IR beams 8 to 30 cm ahead".
  The IRArray entity may re-aim the beams (`hit_distances`); the no-hit reading (-1 in
  MuJoCo) is mapped to the sensor's maximum range in IRArray, in one place.
-->
<mujoco model="ir_array">
  <default>
    <default class="ir">
      <site type="sphere" size="0.002" group="4" rgba="1 0 0 1"/>
      <geom contype="0" conaffinity="0" group="2" rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>
  <worldbody>
    <body name="bracket" childclass="ir">
      <geom name="bracket" type="box" size="0.006 0.012 0.006" pos="-0.006 0 0" mass="0.005"/>
      <site name="ir01" zaxis="0.41576 0 -0.90947"/>  <!-- 65.4 deg down, floor hit 8.0 cm ahead -->
      <site name="ir02" zaxis="0.51249 0 -0.85869"/>  <!-- 59.2 deg down, floor hit 10.4 cm ahead -->
      <site name="ir03" zaxis="0.59302 0 -0.80518"/>  <!-- 53.6 deg down, floor hit 12.9 cm ahead -->
      <site name="ir04" zaxis="0.65901 0 -0.75213"/>  <!-- 48.8 deg down, floor hit 15.3 cm ahead -->
      <site name="ir05" zaxis="0.71265 0 -0.70152"/>  <!-- 44.5 deg down, floor hit 17.8 cm ahead -->
      <site name="ir06" zaxis="0.75617 0 -0.65438"/>  <!-- 40.9 deg down, floor hit 20.2 cm ahead -->
      <site name="ir07" zaxis="0.79154 0 -0.61112"/>  <!-- 37.7 deg down, floor hit 22.7 cm ahead -->
      <site name="ir08" zaxis="0.82042 0 -0.57176"/>  <!-- 34.9 deg down, floor hit 25.1 cm ahead -->
      <site name="ir09" zaxis="0.84415 0 -0.53610"/>  <!-- 32.4 deg down, floor hit 27.6 cm ahead -->
      <site name="ir10" zaxis="0.86378 0 -0.50387"/>  <!-- 30.3 deg down, floor hit 30.0 cm ahead -->
    </body>
  </worldbody>
  <sensor>
    <rangefinder name="ir01_range" site="ir01"/>
    <rangefinder name="ir02_range" site="ir02"/>
    <rangefinder name="ir03_range" site="ir03"/>
    <rangefinder name="ir04_range" site="ir04"/>
    <rangefinder name="ir05_range" site="ir05"/>
    <rangefinder name="ir06_range" site="ir06"/>
    <rangefinder name="ir07_range" site="ir07"/>
    <rangefinder name="ir08_range" site="ir08"/>
    <rangefinder name="ir09_range" site="ir09"/>
    <rangefinder name="ir10_range" site="ir10"/>
  </sensor>
</mujoco>
