<!-- The arm's defaults (included by arm6.xml): the STS3215 joints as a plain MuJoCo model writes them, a
     position actuator standing in for the servo, its friction as frictionloss and damping. -->
<mujocoinclude>
  <default>
    <default class="sts3215">
      <joint type="hinge" damping="0.6" armature="0.028" frictionloss="0.1" range="-2.0 2.0"/>
      <position kp="17.8" forcerange="-3.35 3.35" ctrlrange="-2.0 2.0"/>
      <default class="gripper">
        <joint range="-0.2 1.7"/>
        <position ctrlrange="-0.2 1.7"/>
      </default>
    </default>
    <default class="visual">
      <geom type="mesh" contype="0" conaffinity="0" group="2" rgba="0.15 0.15 0.15 1"/>
    </default>
    <default class="link">
      <geom type="mesh" mesh="link" contype="0" conaffinity="0" rgba="0.95 0.75 0.2 1"/>
    </default>
  </default>
</mujocoinclude>
