<!--
  A planar 2-link arm (shoulder and elbow hinges about y, gravity in the arm's plane) with a
  torque motor on each hinge. It belongs to no paper: it is the example of running any MJCF
  model in mjfriction. Friction is not in this file: the scenario's [friction.<joint>] tables
  add one friction actuator per hinge through MjSpec (models/arm2/README.md).
-->
<mujoco model="arm2">
  <compiler angle="radian" autolimits="true"/>

  <!-- 1 ms physics step, Euler (the friction state update is an exact discrete step). -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>

  <default>
    <default class="link">
      <joint type="hinge" axis="0 1 0" damping="0.05" armature="0.001" frictionloss="0"/>
      <geom type="capsule" contype="0" conaffinity="0" rgba="0.3 0.5 0.8 1"/>
    </default>
    <default class="motor">
      <motor gear="1" ctrlrange="-30 30"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 -2 3" dir="0 1 -1"/>
    <body name="upper_arm" pos="0 0 1">
      <joint name="shoulder" class="link"/>
      <!-- 0.5 m aluminium-tube-like link, 1 kg -->
      <geom name="upper_arm_geom" class="link" fromto="0 0 0 0.5 0 0" size="0.03" mass="1.0"/>
      <body name="forearm" pos="0.5 0 0">
        <joint name="elbow" class="link"/>
        <!-- 0.4 m link, 0.6 kg -->
        <geom name="forearm_geom" class="link" fromto="0 0 0 0.4 0 0" size="0.025" mass="0.6"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder_motor" class="motor" joint="shoulder"/>
    <motor name="elbow_motor" class="motor" joint="elbow"/>
  </actuator>

  <keyframe>
    <!-- Both links horizontal, at rest: gravity loads both hinges. -->
    <key name="home" qpos="0 0" qvel="0 0"/>
  </keyframe>
</mujoco>
