<!--
  Cart-on-rail double inverted pendulum (Fang, Chen & Cheang 2001, P2 section II, Fig. 1):
  a cart belt-driven by a DC motor along a 0.75 m rail with end stops, link 1 on a hinge on the
  cart, link 2 on a hinge at the top of link 1. Both hinges turn about y; a positive angle leans
  a link towards +x. Dynamics of P2 eq. (1): F(q) qdd + G(q, qd) qd + H(q) = L(q, u).
  The numbers here are the identified defaults (models/pendulum/README.md); the plant
  (src/mjfriction/plants/pendulum.py) sets them from the scenario through MjSpec.
  Coulomb friction on the three joints is injected by user actuators (the scenario's
  [friction.<joint>] laws); viscous friction (and the motor's back-EMF on the cart) is the
  joints' damping, which the linearisation at the upright sees.
-->
<mujoco model="pendulum">
  <compiler angle="radian" autolimits="true"/>

  <!-- 1 ms physics step: 8 steps per 8 ms control period (P2 eq. 5). -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="top" pos="0 -1 2" dir="0 0.5 -1"/>
    <geom name="floor" type="plane" size="1 0.5 0.01" pos="0 0 -0.1" rgba="0.85 0.85 0.85 1"/>
    <!-- Rail 0.75 m between the inner faces of the stops (P2 section II). -->
    <geom name="rail" type="box" size="0.395 0.01 0.005" pos="0 0 -0.03" rgba="0.4 0.4 0.45 1"/>
    <!-- End stops: the only geoms the cart collides with (contype 1 <-> conaffinity 1). -->
    <geom name="stop_left" type="box" size="0.02 0.04 0.04" pos="-0.395 0 0" contype="1" conaffinity="1" rgba="0.6 0.1 0.1 1"/>
    <geom name="stop_right" type="box" size="0.02 0.04 0.04" pos="0.395 0 0" contype="1" conaffinity="1" rgba="0.6 0.1 0.1 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="cart_slide" type="slide" axis="1 0 0" damping="12.58"/>
      <inertial pos="0 0 0" mass="1.539" diaginertia="0.002 0.002 0.002"/>
      <geom name="cart_geom" type="box" size="0.05 0.04 0.02" mass="0" contype="1" conaffinity="1" rgba="0.2 0.4 0.8 1"/>
      <body name="link1" pos="0 0 0">
        <joint name="hinge1" type="hinge" axis="0 1 0" damping="0.00134"/>
        <inertial pos="0 0 0.1318" mass="0.3" diaginertia="0.0047 0.0047 0.00001"/>
        <geom name="link1_geom" type="capsule" fromto="0 0 0 0 0 0.3171" size="0.008" mass="0" rgba="0.9 0.6 0.1 1"/>
        <body name="link2" pos="0 0 0.3171">
          <joint name="hinge2" type="hinge" axis="0 1 0" damping="0.00066"/>
          <inertial pos="0 0 0.1611" mass="0.1606" diaginertia="0.00139 0.00139 0.00001"/>
          <geom name="link2_geom" type="capsule" fromto="0 0 0 0 0 0.3221" size="0.006" mass="0" rgba="0.1 0.7 0.3 1"/>
          <!-- The tip of link 2, a massless frame (no joint): its position closes the 3-D replay's chain. -->
          <body name="link2_tip" pos="0 0 0.3221"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- Amplifier + DC motor + belt: force = Ka*u on the cart, u in volts, |u| <= 10 V (P2: +-10 V D/A). -->
    <motor name="cart_motor" joint="cart_slide" gear="5.64" ctrlrange="-10 10"/>
    <!-- Coulomb friction of each joint (bias callback; internal state as activation). -->
    <general name="cart_friction" joint="cart_slide" gaintype="fixed" gainprm="0" biastype="user"/>
    <general name="hinge1_friction" joint="hinge1" gaintype="fixed" gainprm="0" biastype="user"/>
    <general name="hinge2_friction" joint="hinge2" gaintype="fixed" gainprm="0" biastype="user"/>
  </actuator>

  <sensor>
    <jointpos name="cart_pos" joint="cart_slide"/>
    <jointpos name="hinge1_pos" joint="hinge1"/>
    <jointpos name="hinge2_pos" joint="hinge2"/>
  </sensor>
</mujoco>
