"""The servo bench: a position-controlled servo (any actuator description) holding a point mass on an arm.

The bench of ``shared/reference/sts3215`` (BAM's ``Pendulum`` testbench and its actuator models, written again
from their equations; ``models/servo_pendulum/README.md``). State: the shaft angle ``q`` (rad, 0 hanging down)
and velocity ``dq``. Dynamics (BAM ``Pendulum`` and ``Simulator.step``):

.. math::

    (m l^2 + m_a l^2/3 + J_a)\\,\\ddot q = \\tau_{drive} - (m + m_a/2) g l \\sin(q + q_{off}) - \\tau_f

with ``m_a`` the arm's own mass (a uniform rod; 0 where the log has none) and the firmware
(:class:`mjfriction.actuators.Firmware`, the mode of the servo's description) setting the drive once per control
period (the log's sample): in ``voltage`` mode ``tau_drive = e (kt/R V - kt^2/R dq)`` with ``V`` the duty cycle of
the supply, in the PD modes the torque the firmware computes. ``e`` is the torque enable (1 on, 0 off: the mass
swings freely, friction and gravity still act). ``q_offset`` tilts the arm's rest direction: gravity sees
``q + q_offset``, as BAM's simulator. The friction ``tau_f`` is the scenario's law on ``shaft`` through the
callback; its load-dependent laws see the drive torque (motor + back-EMF) and the external (gravity) torque of
the stick context.

Commands: ``goal`` (rad), ``enable`` (1/0). Signals: ``q`` (rad), ``dq`` (rad/s), ``V`` (the motor actuator's
control: V in voltage mode, N·m in the PD modes).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from ..actuators.firmware import Firmware
from ..params import param
from ..registry import plants
from .base import Plant
from .contract import Command, Coordinate, Joint, SignalSpec, constant

__all__ = ["ServoPendulumParams", "ServoPendulumConstants", "ServoPendulum", "STS3215_GOAL_RATE"]

_BAM = "BAM's STS3215 actuator (Rhoban/bam, bam/feetech/actuator.py)"
STS3215_GOAL_RATE = 3400 * 2 * math.pi / 4096
"""rad/s: the STS3215 firmware's goal-rate limit (3400 steps/s of 4096 per turn; BAM's ``max_velocity``)."""


@dataclass(frozen=True)
class ServoPendulumParams:
    """The bench (from each log: mass, length, kp, vin) and the servo (identified: kt, R, armature, q_offset)."""

    mass: float = param(0.535, unit="kg", source="log field mass", doc="point mass m", min=0.0, exclusive_min=True)
    length: float = param(0.1, unit="m", source="log field length", doc="arm length l", min=0.0, exclusive_min=True)
    kp: float = param(32.0, unit="1", source="log field kp", doc="firmware proportional gain", min=0.0)
    vin: float = param(15.0, unit="V", source="log field vin (BAM's choice: 15 V in every log; input_volts reads "
                       "about 12)", doc="supply voltage the duty cycle applies", min=0.0)
    error_gain: float = param(0.166, unit="1/rad", source=_BAM + " (the source measured 0.1649 with a scope)",
                              doc="duty cycle per rad of error and unit of kp", min=0.0)
    error_gain_ratio: float = param(1.0, unit="1", source=_BAM, doc="identified factor on error_gain", min=0.0)
    max_duty: float = param(0.97, unit="1", source=_BAM + " (measured with an oscilloscope)",
                            doc="duty-cycle limit", min=0.0, max=1.0)
    goal_rate: float = param(STS3215_GOAL_RATE, unit="rad/s", source=_BAM + " (3400*2*pi/4096)",
                             doc="firmware goal-rate limit; 0: none", min=0.0)
    kt: float = param(3.607, unit="N·m/A", source="published/m1.json (BAM's fit)", doc="torque constant",
                      min=0.0, exclusive_min=True)
    R: float = param(9.817, unit="ohm", source="published/m1.json (BAM's fit)", doc="winding resistance",
                     min=0.0, exclusive_min=True)
    armature: float = param(0.02777, unit="kg·m²", source="published/m1.json (BAM's fit)",
                            doc="rotor inertia reflected to the shaft", min=0.0)
    q_offset: float = param(-0.01364, unit="rad", source="published/m1.json (BAM's fit)",
                            doc="rest-direction offset of the arm (gravity sees q + q_offset, as BAM's Simulator)",
                            min=-0.5, max=0.5)
    mode: str = param("voltage", unit="-", source="the actuator description's firmware.mode (actuators/)",
                      doc="the firmware loop (voltage: a duty cycle; current_pd, torque_pd: a PD loop's torque)",
                      choices=("voltage", "current_pd", "torque_pd"))
    arm_mass: float = param(0.0, unit="kg", source="log field arm_mass (BAM's Pendulum: a uniform rod; 0: none)",
                            doc="the arm's own mass, spread along it", min=0.0)
    current_limit: float = param(0.0, unit="A", source="the actuator description (BAM VoltageControlledActuator "
                                 "max_current)", doc="voltage mode's current limit as a duty window; 0: none", min=0.0)
    damping: float = param(0.0, unit="A^0.5·s/rad^0.5 or N·m·s/rad", source="the actuator description or the log "
                           "(BAM ErobActuator, UnitreeGo1Actuator)", doc="the PD modes' damping", min=0.0)
    max_current: float = param(12.0, unit="A", source="BAM ErobActuator max_amps", doc="current_pd's current limit",
                               min=0.0)
    max_torque: float = param(23.7, unit="N·m", source="BAM UnitreeGo1Actuator", doc="torque_pd's torque limit",
                              min=0.0)
    torque_ratio: float = param(1.0, unit="1", source="BAM UnitreeGo1Actuator ratio", doc="torque_pd's factor on "
                                "the P term", min=0.0)
    ff_coulomb: float = param(0.0, unit="N·m", source="testbed: a compensator, not the STS3215's firmware",
                              doc="friction feed-forward added to the firmware's voltage: R/kt*ff_coulomb*sgn(r), "
                              "r the rate of the rate-limited goal", min=0.0)
    ff_viscous: float = param(0.0, unit="N·m·s/rad", source="testbed: a compensator, not the STS3215's firmware",
                              doc="viscous part of the feed-forward: R/kt*ff_viscous*r", min=0.0)
    q0: float = param(0.0, unit="rad", source="log: the first sample's position", doc="initial angle")
    dq0: float = param(0.0, unit="rad/s", source="log: the first sample's speed", doc="initial velocity")


@dataclass(frozen=True)
class ServoPendulumConstants:
    """Constants read from the compiled model."""

    inertia: float = constant("kg·m²", "m l^2 + m_a l^2/3 + armature about the shaft")
    gravity_torque: float = constant("N·m", "(m + m_a/2) g l (the gravity torque's amplitude)")
    kt_over_R: float = constant("N·m/V", "gain of actuator motor")
    dt: float = constant("s", "physics step")


@plants.register
class ServoPendulum(Plant):
    """The servo bench (see the module docstring)."""

    model_name: ClassVar[str] = "servo_pendulum"
    Params: ClassVar[type] = ServoPendulumParams
    Constants: ClassVar[type] = ServoPendulumConstants
    joints: ClassVar[tuple[Joint, ...]] = (Joint("shaft", "hinge"),)
    commands: ClassVar[tuple[Command, ...]] = (
        Command("goal", "motor", "rad", "goal position of the firmware's loop"),
        Command("enable", "emf", "1", "torque enable (1 on, 0 off)"))
    signals: ClassVar[tuple[SignalSpec, ...]] = (
        SignalSpec("q", "rad", "joint shaft", "shaft angle (0 hanging down)"),
        SignalSpec("dq", "rad/s", "joint shaft", "shaft velocity"),
        SignalSpec("V", "V", "actuator motor", "voltage the firmware applies"))
    coordinates: ClassVar[tuple[Coordinate, ...]] = (
        Coordinate("q", "shaft", position="q", velocity="dq", acceleration="ddq", unit="rad", command="goal"),)
    friction_joints: ClassVar[dict[str, str]] = {"shaft": "shaft_friction"}
    bodies: ClassVar[tuple[str, ...]] = ("arm", "mass")

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Set the mass and its arm (length, rest offset ``q_offset``, a uniform rod's mass), the shaft's armature and
        the motor's gains for the firmware's mode from the parameters on ``spec`` (BAM's Pendulum)."""
        p: ServoPendulumParams = self.params
        mass = spec.body("mass")
        mass.mass = p.mass
        # the arm's rest direction tilted by q_offset about the shaft (the y axis). A hinge about +y turns the
        # down vector (0, 0, -l) to (-l sin q, 0, -l cos q), whose gravity torque is -m g l sin q: the mass at
        # (-l sin q_offset, 0, -l cos q_offset) makes it -m g l sin(q + q_offset), BAM's Pendulum.compute_bias
        # at q + q_offset (bam/simulate.py)
        direction = (-math.sin(p.q_offset), -math.cos(p.q_offset))
        mass.pos = [p.length * direction[0], 0.0, p.length * direction[1]]
        spec.geom("rod").fromto = [0.0, 0.0, 0.0, *mass.pos]
        if p.arm_mass > 0.0:  # a uniform rod: m_a l^2/3 about the shaft, its weight at l/2 (BAM's Pendulum)
            arm = spec.body("arm")
            arm.explicitinertial = True
            arm.mass = p.arm_mass
            arm.ipos = [0.5 * p.length * direction[0], 0.0, 0.5 * p.length * direction[1]]
            i = p.arm_mass * p.length ** 2 / 12.0
            arm.inertia = [i, i, 1e-10]
        spec.joint("shaft").armature = p.armature
        if p.mode == "voltage":
            spec.actuator("motor").gainprm[0] = p.kt / p.R
            spec.actuator("emf").gainprm[2] = -p.kt ** 2 / p.R
        else:  # the PD firmwares compute the torque itself (N·m), back-EMF bounds included
            spec.actuator("motor").gainprm[0] = 1.0
            spec.actuator("emf").gainprm[2] = 0.0

    def post_compile(self) -> None:
        j = self._id(mujoco.mjtObj.mjOBJ_JOINT, "shaft")
        self._q, self._d = int(self.model.jnt_qposadr[j]), int(self.model.jnt_dofadr[j])
        self._motor = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "motor")
        self._emf = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "emf")
        self._firmware = Firmware(self.params)

    COMPILED_FIELDS: ClassVar[tuple[str, ...]] = ("mass", "length", "armature", "kt", "R", "q_offset", "arm_mass",
                                                  "mode")
    """The parameters written into the compiled model (:meth:`edit_spec`); the others are the firmware's and the
    initial state's, which :meth:`retune` changes without compiling again."""

    def retune(self, params: ServoPendulumParams) -> None:
        """Take ``params`` (the firmware's gains, supply, limiter, feed-forward, initial state) without compiling
        the model again, and reset: as a plant built with ``params``. Raises ValueError where ``params``
        differs in a field of :data:`COMPILED_FIELDS` (those need a new plant)."""
        changed = [f for f in self.COMPILED_FIELDS if getattr(params, f) != getattr(self.params, f)]
        if changed:
            raise ValueError(f"retune cannot change {', '.join(changed)}: they are in the compiled model")
        self.params = dataclasses.replace(params)
        self.post_compile()
        self.reset()

    def initial_state(self):
        m = self.model
        qpos, qvel = np.zeros(m.nq), np.zeros(m.nv)
        qpos[self._q], qvel[self._d] = self.params.q0, self.params.dq0
        return qpos, qvel

    def reset(self) -> None:
        self._goal = 0.0
        self._firmware.reset()
        self._enable = 1.0
        super().reset()

    def set_command(self, u: dict[str, float]) -> None:
        """Hold the goal and the enable; the firmware turns them into a voltage at the next :meth:`step`."""
        self._goal = float(u.get("goal", self._goal))
        self._enable = 1.0 if u.get("enable", self._enable) else 0.0

    def drive(self, n: int = 1) -> None:
        """The firmware's update for the next ``n`` physics steps (:class:`~mjfriction.actuators.Firmware`): the
        drive from the angle and velocity now, held."""
        d = self.data
        d.ctrl[self._motor], d.ctrl[self._emf] = self._firmware.update(
            self._goal, float(d.qpos[self._q]), float(d.qvel[self._d]), n * self.dt, self._enable)

    def step(self, n: int = 1) -> None:
        """The firmware sets the voltage from the angle now (held over the ``n`` steps), then the physics runs."""
        self.drive(n)
        super().step(n)

    def true_state(self) -> dict[str, float]:
        d = self.data
        return {"q": float(d.qpos[self._q]), "dq": float(d.qvel[self._d]), "V": float(d.ctrl[self._motor])}

    def constants(self) -> ServoPendulumConstants:
        m, p = self.model, self.params
        body = self._id(mujoco.mjtObj.mjOBJ_BODY, "mass")
        mass, arm = float(m.body_mass[body]), float(m.body_mass[self._id(mujoco.mjtObj.mjOBJ_BODY, "arm")])
        return ServoPendulumConstants(inertia=(mass + arm / 3) * p.length ** 2 + float(m.dof_armature[self._d]),
                                      gravity_torque=(mass + arm / 2) * abs(float(m.opt.gravity[2])) * p.length,
                                      kt_over_R=float(m.actuator_gainprm[self._motor, 0]), dt=float(m.opt.timestep))
