<!--
  Sliding wagon pulled through a string (Merzouki, Cadiou & M'Sirdi 2002, Fig. 1 right).
  A motorised part (driver) moves at x1(t); a string of stiffness k with a dash-pot c
  pulls the wagon of mass m, which rubs on the floor.  See README.md beside this file
  for the source of every value.  The code edits these values through mujoco.MjSpec
  from the scenario; the numbers here are P1's simulation constants (section IV).
-->
<mujoco model="wagon">
  <compiler angle="radian" autolimits="true"/>

  <!-- 1 ms physics step (P1 verification target); Euler integrator: the friction state is
       updated by an exact discrete step written as an activation rate (see injection.py). -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <default>
    <default class="rail">
      <joint type="slide" axis="1 0 0" limited="false" damping="0" armature="0" frictionloss="0"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1"/>
    <!-- The floor is visual: friction with it is the wagon_friction actuator, not MuJoCo contact. -->
    <geom name="floor" class="visual" type="plane" size="20 1 0.05" rgba="0.8 0.8 0.8 1"/>

    <!-- Driven part: the kinematic input x1(t) = x1(0) + v1*t, realised in the model so that MuJoCo steps a
         whole control period without Python: an armature of 1e12 kg makes the string's pull (a few N) change
         v1 by ~1e-13 m/s per 10 ms period, and the plant resets x1 and v1 exactly at every period boundary. -->
    <body name="driver" pos="0.5 0 0.1">
      <joint name="driver_slide" class="rail" armature="1e12"/>
      <geom name="driver_geom" class="visual" type="box" size="0.05 0.1 0.1" mass="1" rgba="0.2 0.4 0.8 1"/>
    </body>

    <!-- Wagon, mass m = 1 kg (P1 section IV). -->
    <body name="wagon" pos="0 0 0.1">
      <joint name="wagon_slide" class="rail"/>
      <geom name="wagon_geom" class="visual" type="box" size="0.15 0.1 0.1" mass="1" rgba="0.8 0.3 0.2 1"/>
    </body>
  </worldbody>

  <tendon>
    <!-- String elongation rho = x1 - x (joint coordinates); k = 1 N/m, c = 1 N.s/m (P1 section IV). -->
    <fixed name="string" stiffness="1" damping="1" springlength="0 0">
      <joint joint="driver_slide" coef="1"/>
      <joint joint="wagon_slide" coef="-1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- Control force U on the wagon (P1 eq. 20).  Drives come before friction actuators. -->
    <motor name="wagon_force" joint="wagon_slide" gear="1"/>
    <!-- Friction wagon/floor: force from the friction law (bias callback); its internal
         state is the activation (actdim is set to the law's n_state by the plant). -->
    <general name="wagon_friction" joint="wagon_slide" dyntype="user" actdim="1"
             gaintype="fixed" gainprm="0" biastype="user"/>
  </actuator>

  <sensor>
    <jointpos name="wagon_pos" joint="wagon_slide"/>
    <jointvel name="wagon_vel" joint="wagon_slide"/>
    <jointpos name="driver_pos" joint="driver_slide"/>
    <jointvel name="driver_vel" joint="driver_slide"/>
    <tendonpos name="string_elongation" tendon="string"/>
  </sensor>

  <keyframe>
    <!-- String preloaded to alpha0 = 8 N (x1(0) = alpha0/k = 8 m), wagon at rest at 0. -->
    <key name="home" qpos="8 0" qvel="0.05 0"/>
  </keyframe>
</mujoco>
