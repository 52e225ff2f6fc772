<!--
  IR range array for stepover_suite: ten rangefinders on a small bracket at the
  quadruped's chest, front-right corner (in front of the right foreleg), as in the
  paper's Fig. 4. Each site's +z axis is its beam. The pitches are set so that, with the
  bracket 17.5 cm above the floor (the standing pose), the floor hits lie on a line
  along the walking direction, 10 to 50 cm ahead of the bracket, evenly spaced.
  Sensor 1 (ir01) is the nearest beam, sensor 10 (ir10) the farthest.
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
      <site name="ir01" zaxis="0.49614 0 -0.86824"/>  <!-- 60.3 deg down, floor hit 10.0 cm ahead -->
      <site name="ir02" zaxis="0.63657 0 -0.77122"/>  <!-- 50.5 deg down, floor hit 14.4 cm ahead -->
      <site name="ir03" zaxis="0.73356 0 -0.67962"/>  <!-- 42.8 deg down, floor hit 18.9 cm ahead -->
      <site name="ir04" zaxis="0.80000 0 -0.60000"/>  <!-- 36.9 deg down, floor hit 23.3 cm ahead -->
      <site name="ir05" zaxis="0.84609 0 -0.53304"/>  <!-- 32.2 deg down, floor hit 27.8 cm ahead -->
      <site name="ir06" zaxis="0.87876 0 -0.47726"/>  <!-- 28.5 deg down, floor hit 32.2 cm ahead -->
      <site name="ir07" zaxis="0.90248 0 -0.43073"/>  <!-- 25.5 deg down, floor hit 36.7 cm ahead -->
      <site name="ir08" zaxis="0.92011 0 -0.39167"/>  <!-- 23.1 deg down, floor hit 41.1 cm ahead -->
      <site name="ir09" zaxis="0.93349 0 -0.35860"/>  <!-- 21.0 deg down, floor hit 45.6 cm ahead -->
      <site name="ir10" zaxis="0.94386 0 -0.33035"/>  <!-- 19.3 deg down, floor hit 50.0 cm ahead -->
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
