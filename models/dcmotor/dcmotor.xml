<!--
  Direct-drive brush DC motor (Leonard & Krishnaprasad, P4 section 4), dynamics of P4 eq. (5):
      thdd + c1*thd = -c2*Tf + c3*u,   with c1 = b/J, c2 = 1/J, c3 = K/J.
  A rotor of inertia J on a hinge, a motor of torque constant K (N.m per volt of
  amplifier input, quasi-static electrics), joint damping b (viscous + back-EMF),
  and the bearing friction Tf injected as a user actuator. Values are edited from
  the scenario through mujoco.MjSpec; see README.md beside this file for every source.
-->
<mujoco model="dcmotor">
  <compiler angle="radian" autolimits="true"/>

  <!-- 1 ms physics step: 20 steps per 50 Hz control period. -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 0"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1"/>
    <body name="stator" pos="0 0 0.1">
      <geom name="stator_geom" type="cylinder" size="0.12 0.04" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    </body>
    <!-- Rotor: inertia about the axis is J (set by the plant); the arm shows the angle. -->
    <body name="rotor" pos="0 0 0.2">
      <joint name="rotor_hinge" type="hinge" axis="0 0 1" damping="0.01" armature="0" frictionloss="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.02"/>
      <geom name="rotor_disc" type="cylinder" size="0.1 0.02" contype="0" conaffinity="0" mass="0" rgba="0.8 0.5 0.2 1"/>
      <geom name="rotor_arm" type="box" pos="0.15 0 0.03" size="0.15 0.01 0.01" contype="0" conaffinity="0" mass="0" rgba="0.9 0.9 0.9 1"/>
      <site name="arm_tip" pos="0.3 0 0.03"/>
    </body>
  </worldbody>

  <actuator>
    <!-- Amplifier + motor: torque = K*u, u in volts, |u| <= u_max (set by the plant). Drives come first. -->
    <motor name="motor" joint="rotor_hinge" gear="0.1" ctrlrange="-10 10"/>
    <!-- Bearing friction Tf (bias callback; internal state as activation). -->
    <general name="rotor_friction" joint="rotor_hinge" dyntype="user" actdim="1"
             gaintype="fixed" gainprm="0" biastype="user"/>
  </actuator>

  <sensor>
    <jointpos name="rotor_pos" joint="rotor_hinge"/>
    <jointvel name="rotor_vel" joint="rotor_hinge"/>
  </sensor>
</mujoco>
