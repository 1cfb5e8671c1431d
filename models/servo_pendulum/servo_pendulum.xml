<!--
  The pendulum bench of the STS3215 logs (shared/reference/sts3215/README.md; BAM's Pendulum testbench):
  a point mass `mass` at `length` on the servo's output shaft, q = 0 hanging down, the rotor's reflected
  inertia as the hinge's armature. The servo (src/mjfriction/plants/servo_pendulum.py) is two actuators:
      motor  tau = kt/R * V              (ctrl V: the firmware's duty cycle times the supply, 0 when off)
      emf    tau = -kt^2/R * dq * enable (ctrl enable: 1 with the torque on, 0 off)
  so that the motor torque is kt/R V - kt^2/R dq while on and zero while off, as BAM's actuator model. The
  plant sets mass, length, armature, kt/R and the gravity offset through MjSpec from each log.
  Friction is the user actuator `shaft_friction` (the scenario's law; never joint frictionloss).
-->
<mujoco model="servo_pendulum">
  <compiler angle="radian" autolimits="true"/>

  <!-- 5 ms: one physics step per logged sample (the logs' dt), as BAM integrates; physics_dt may refine it. -->
  <option timestep="0.005" integrator="Euler" gravity="0 0 -9.80665"/>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="top" pos="0 -1 2" dir="0 0.5 -1"/>
    <geom name="housing" type="box" size="0.02 0.025 0.012" pos="0 0.04 0" rgba="0.15 0.15 0.15 1"/>
    <body name="arm" pos="0 0 0">
      <joint name="shaft" type="hinge" axis="0 1 0" armature="0.0001"/>
      <!-- the point mass: its position is set by the plant (length, gravity offset) -->
      <body name="mass" pos="0 0 -0.1">
        <inertial pos="0 0 0" mass="0.5" diaginertia="1e-10 1e-10 1e-10"/>
        <geom name="mass_geom" type="sphere" size="0.02" mass="0" rgba="0.8 0.3 0.2 1"/>
      </body>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 -0.1" size="0.004" mass="0" rgba="0.6 0.6 0.6 1"/>
    </body>
  </worldbody>

  <actuator>
    <!-- the motor's voltage term kt/R * V (N·m per V: set by the plant) -->
    <general name="motor" joint="shaft" gaintype="fixed" gainprm="0.37" biastype="none"/>
    <!-- the back-EMF term: gain = -kt^2/R * velocity (affine gain), times ctrl = torque enable (0 or 1) -->
    <general name="emf" joint="shaft" gaintype="affine" gainprm="0 0 -1.3" biastype="none"/>
    <!-- friction (bias callback), declared after the drives -->
    <general name="shaft_friction" joint="shaft" gaintype="fixed" gainprm="0" biastype="user"/>
  </actuator>

  <sensor>
    <jointpos name="position" joint="shaft"/>
    <jointvel name="velocity" joint="shaft"/>
  </sensor>
</mujoco>
