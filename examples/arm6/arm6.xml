<!--
  A 6-joint desk arm driven by Feetech STS3215 servos (the layout of TheRobotStudio's SO-101: base pan,
  shoulder, elbow, wrist pitch, wrist roll, gripper), written as a plain MuJoCo model writes one: joint
  classes with frictionloss and damping, position actuators, keyframes, meshes in meshes/ and its defaults
  in an included file. It is the example robot of docs/engine-plugin.md: `mjfriction export --params ...
  --model examples/arm6/arm6.xml --joint ... --replace` puts an identified servo on every joint.
  Masses and lengths are assumed (an SO-101's order of size: 100-130 mm links, 55 g servos).
-->
<mujoco model="arm6">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>
  <option timestep="0.0025" integrator="implicitfast"/>

  <include file="defaults.xml"/>

  <asset>
    <mesh name="servo_case" file="servo_case.stl"/>
    <mesh name="link" file="link.stl"/>
  </asset>

  <worldbody>
    <light name="top" pos="0 -0.6 1.2" dir="0 0.5 -1"/>
    <geom name="floor" type="plane" size="0.5 0.5 0.01" rgba="0.8 0.8 0.8 1"/>
    <body name="base" pos="0 0 0.02">
      <geom name="base_plate" type="cylinder" size="0.05 0.02" rgba="0.2 0.2 0.2 1" mass="0.3"/>
      <body name="pan" pos="0 0 0.03">
        <joint name="shoulder_pan" class="sts3215" axis="0 0 1"/>
        <geom class="visual" mesh="servo_case" mass="0.055"/>
        <body name="upper_arm" pos="0 0 0.03">
          <joint name="shoulder_lift" class="sts3215" axis="0 1 0"/>
          <geom class="link" pos="0 0 0.05" mass="0.06"/>
          <body name="forearm" pos="0 0 0.11">
            <joint name="elbow_flex" class="sts3215" axis="0 1 0"/>
            <geom class="visual" mesh="servo_case" mass="0.055"/>
            <geom class="link" pos="0 0 0.06" mass="0.06"/>
            <body name="wrist" pos="0 0 0.13">
              <joint name="wrist_flex" class="sts3215" axis="0 1 0"/>
              <geom class="visual" mesh="servo_case" mass="0.055"/>
              <body name="hand" pos="0 0 0.04">
                <joint name="wrist_roll" class="sts3215" axis="0 0 1"/>
                <geom class="visual" mesh="servo_case" mass="0.055"/>
                <geom name="palm" type="box" size="0.02 0.012 0.02" pos="0 0 0.03" rgba="0.95 0.75 0.2 1"
                      contype="0" conaffinity="0" mass="0.03"/>
                <body name="jaw" pos="0.015 0 0.05">
                  <joint name="gripper" class="gripper" axis="0 1 0"/>
                  <geom name="jaw" type="box" size="0.004 0.01 0.03" pos="0 0 0.03" rgba="0.95 0.75 0.2 1"
                        contype="0" conaffinity="0" mass="0.02"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="shoulder_pan" class="sts3215" joint="shoulder_pan"/>
    <position name="shoulder_lift" class="sts3215" joint="shoulder_lift"/>
    <position name="elbow_flex" class="sts3215" joint="elbow_flex"/>
    <position name="wrist_flex" class="sts3215" joint="wrist_flex"/>
    <position name="wrist_roll" class="sts3215" joint="wrist_roll"/>
    <position name="gripper" class="gripper" joint="gripper"/>
  </actuator>

  <keyframe>
    <!-- folded, the shoulder and elbow loaded by gravity -->
    <key name="home" qpos="0 -1.57 1.57 0.8 0 0" ctrl="0 -1.57 1.57 0.8 0 0"/>
    <!-- reaching forward -->
    <key name="reach" qpos="0.5 0.6 0.5 0.3 0.2 0.5" ctrl="0.5 0.6 0.5 0.3 0.2 0.5"/>
  </keyframe>
</mujoco>
