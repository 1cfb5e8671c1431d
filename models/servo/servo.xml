<!--
  The servo mass of P0 (a simple servo-mechanism, Fig. 2): one mass m on a rail, driven by the force Fe,
  braked by Karnopp friction (P0 section 2: Fc = 6 N, Fs = 25 N, dv = 0.02 m/s, m = 2 kg):
      m ydd = Fe(t) - Ff
  The friction is the user actuator `mass_friction` (the scenario's [friction] law); the plant
  (src/mjfriction/plants/servo.py) sets the mass from the scenario through MjSpec.
-->
<mujoco model="servo">
  <compiler angle="radian" autolimits="true"/>

  <!-- 1 ms physics step: one step per 1 ms control period. -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 0"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="top" pos="0 -1 2" dir="0 0.5 -1"/>
    <geom name="rail" type="box" size="1.5 0.02 0.01" pos="0.5 0 -0.05" rgba="0.4 0.4 0.45 1"/>
    <body name="mass" pos="0 0 0">
      <joint name="mass_slide" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.01 0.01 0.01"/>
      <geom name="mass_geom" type="box" size="0.08 0.06 0.04" mass="0" rgba="0.2 0.4 0.8 1"/>
    </body>
  </worldbody>

  <actuator>
    <!-- The applied force Fe (N): the servo's command plus the compensation. -->
    <motor name="force" joint="mass_slide" gear="1" ctrlrange="-1000 1000"/>
    <!-- Karnopp friction (bias callback). -->
    <general name="mass_friction" joint="mass_slide" gaintype="fixed" gainprm="0" biastype="user"/>
  </actuator>

  <sensor>
    <jointpos name="position" joint="mass_slide"/>
    <jointvel name="velocity" joint="mass_slide"/>
  </sensor>
</mujoco>
