<!--
  Step-over arena for stepover_suite: a flat floor and one obstacle box.

  Replaces composer's base arena.xml, so it sets the global options itself:
  implicitfast integrator, Newton solver, pyramidal friction cones and no noslip
  iterations (composer's base arena sets cone="elliptic" and noslip_iterations="5",
  which cost about 25% of the step time and are not needed for a walking robot).
  The floor plane is 8 m long (x from -1.5 m to 6.5 m) and 6 m wide (y within ±3 m) so
  that every beam of the IR array hits it during a whole approach, and during a whole
  course, which a robot may end 0.5 m to the side and turned (past a finite plane's
  edge a rangefinder reads -1).
  The obstacle's size and place are set at run time by StepOverArena (geom_size,
  geom_aabb, geom_rbound and body_pos), so moving or resizing it never recompiles.
-->
<mujoco model="stepover_arena">
  <compiler angle="radian" autolimits="true" boundmass="1e-5" boundinertia="1e-11"/>
  <option timestep="0.002" integrator="implicitfast" solver="Newton" cone="pyramidal"
          noslip_iterations="0" iterations="50" ls_iterations="20"/>
  <visual>
    <map znear="0.01"/>
    <headlight diffuse=".6 .6 .6" ambient=".3 .3 .3" specular="0 0 0"/>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".75 .75 .72" rgb2=".62 .62 .6"
             width="300" height="300" mark="edge" markrgb=".3 .3 .3"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0"/>
  </asset>
  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="2.5 0 0" size="4 3 0.05" material="grid"
          contype="1" conaffinity="2" condim="3" friction="1 0.02 0.001"/>
    <body name="obstacle" pos="3 -0.075 0.00425">
      <geom name="obstacle" type="box" size="0.0015 0.04 0.00425" contype="1" conaffinity="2"
            condim="3" friction="1 0.02 0.001" rgba="0.85 0.2 0.15 1"/>
    </body>
  </worldbody>
</mujoco>
