<!--
  Two-inertia rotor (Kamalizadeh 2004, P3 section 1.2, Fig. 1.2): the motor inertia J1 and the load
  inertia J2 turn about one axis, coupled by a belt/axle modelled as a linear spring k1 parallel to a
  damper b1 (the fixed tendon `axle`, length q2 - q1); motor torque Km*u on J1 (u in volts), Coulomb
  friction on the motor (user actuator `motor_friction`, the scenario's law), viscous friction b_1, b_2
  on both (the hinges' damping). P3 eq. (1.1):
      J1 q1dd = Km u + k1 (q2 - q1) + b1 (q2d - q1d) - b_1 q1d - Ffric sgn(q1d)
      J2 q2dd =      - k1 (q2 - q1) - b1 (q2d - q1d) - b_2 q2d
  The numbers are the assumed defaults (models/rotor/README.md); the plant
  (src/mjfriction/plants/rotor.py) sets them from the scenario through MjSpec.
-->
<mujoco model="rotor">
  <compiler angle="radian" autolimits="true"/>

  <!-- 0.5 ms physics step: 2 steps per 1 ms control period. -->
  <option timestep="0.0005" integrator="Euler" gravity="0 0 0"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="top" pos="0 -1 2" dir="0 0.5 -1"/>
    <geom name="base" type="box" size="0.15 0.15 0.01" pos="0 0 -0.02" rgba="0.4 0.4 0.45 1"/>
    <!-- Motor inertia J1 (with its pulley), encoder 1. -->
    <body name="motor" pos="0 0 0.05">
      <joint name="motor_hinge" type="hinge" axis="0 0 1" damping="0.005"/>
      <inertial pos="0 0 0" mass="0.5" diaginertia="0.002 0.002 0.002"/>
      <geom name="motor_disc" type="cylinder" size="0.06 0.015" mass="0" rgba="0.2 0.4 0.8 1"/>
      <geom name="motor_mark" type="box" pos="0.045 0 0.017" size="0.015 0.004 0.003" mass="0" rgba="1 1 1 1"/>
    </body>
    <!-- Load inertia J2, encoder 2, on the same axis above the motor. -->
    <body name="load" pos="0 0 0.15">
      <joint name="load_hinge" type="hinge" axis="0 0 1" damping="0.002"/>
      <inertial pos="0 0 0" mass="0.8" diaginertia="0.004 0.004 0.004"/>
      <geom name="load_disc" type="cylinder" size="0.08 0.015" mass="0" rgba="0.9 0.6 0.1 1"/>
      <geom name="load_mark" type="box" pos="0.065 0 0.017" size="0.015 0.004 0.003" mass="0" rgba="1 1 1 1"/>
    </body>
  </worldbody>

  <tendon>
    <!-- Belt/axle: length q2 - q1; force -k1 (q2 - q1) - b1 (q2d - q1d) along it. -->
    <fixed name="axle" stiffness="0.2" damping="0.002">
      <joint joint="motor_hinge" coef="-1"/>
      <joint joint="load_hinge" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- DC motor: torque Km*u, u in volts, |u| <= 10 V. Drives come first. -->
    <motor name="motor" joint="motor_hinge" gear="0.1" ctrlrange="-10 10"/>
    <!-- Coulomb friction of the motor (bias callback). -->
    <general name="motor_friction" joint="motor_hinge" gaintype="fixed" gainprm="0" biastype="user"/>
  </actuator>

  <sensor>
    <jointpos name="encoder1" joint="motor_hinge"/>
    <jointpos name="encoder2" joint="load_hinge"/>
  </sensor>
</mujoco>
