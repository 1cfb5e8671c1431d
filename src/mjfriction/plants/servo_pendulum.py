"""The STS3215 pendulum bench: a position-controlled hobby servo holding a point mass on an arm.

The bench of ``shared/reference/sts3215`` (BAM's ``Pendulum`` testbench and its voltage-controlled
STS3215 actuator, written again from their equations; ``models/servo_pendulum/README.md``). State: the
shaft angle ``q`` (rad, 0 hanging down) and velocity ``dq``. Dynamics:

.. math::

    (m l^2 + J_a)\\,\\ddot q = e\\,(k_t/R\\,V - k_t^2/R\\,\\dot q) - m g l \\sin(q + q_{off}) - \\tau_f

with the firmware's proportional loop setting the voltage once per control period (the log's sample):
the goal is rate-limited, ``g_s <- clip(goal, g_s - r T, g_s + r T)`` (state starting at 0), the duty cycle
``d = clip(kp * error_gain * error_gain_ratio * (g_s - q), -max_duty, max_duty)`` and ``V = vin * d``; ``e``
is the torque enable (1 on, 0 off: the mass swings freely, friction and gravity still act). ``q_offset``
tilts the arm's rest direction (it enters gravity only, as BAM's). The friction ``tau_f`` is the scenario's
law on ``shaft`` through the callback; its load-dependent laws see the drive torque (motor + back-EMF) and
the external (gravity) torque of the stick context.

Commands: ``goal`` (rad), ``enable`` (1/0). Signals: ``q`` (rad), ``dq`` (rad/s), ``V`` (V, the voltage the
firmware applies in this period).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from ..params import param
from ..registry import register_plant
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
                            doc="rest-direction offset of the arm (gravity sees q + q_offset)", min=-0.5, max=0.5)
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

    inertia: float = constant("kg·m²", "m l^2 + armature about the shaft")
    gravity_torque: float = constant("N·m", "m g l (the gravity torque's amplitude)")
    kt_over_R: float = constant("N·m/V", "gain of actuator motor")
    dt: float = constant("s", "physics step")


@register_plant
class ServoPendulum(Plant):
    """The STS3215 pendulum bench (see the module docstring)."""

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
        p: ServoPendulumParams = self.params
        mass = spec.body("mass")
        mass.mass = p.mass
        # the arm's rest direction tilted by q_offset about the shaft (the y axis): gravity sees q + q_offset
        mass.pos = [p.length * math.sin(p.q_offset), 0.0, -p.length * math.cos(p.q_offset)]
        spec.geom("rod").fromto = [0.0, 0.0, 0.0, *mass.pos]
        spec.joint("shaft").armature = p.armature
        spec.actuator("motor").gainprm[0] = p.kt / p.R
        spec.actuator("emf").gainprm[2] = -p.kt ** 2 / p.R

    def post_compile(self) -> None:
        j = self._id(mujoco.mjtObj.mjOBJ_JOINT, "shaft")
        self._q, self._d = int(self.model.jnt_qposadr[j]), int(self.model.jnt_dofadr[j])
        self._motor = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "motor")
        self._emf = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "emf")
        p: ServoPendulumParams = self.params
        self._duty_gain = p.kp * p.error_gain * p.error_gain_ratio

    COMPILED_FIELDS: ClassVar[tuple[str, ...]] = ("mass", "length", "armature", "kt", "R", "q_offset")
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
        self._goal_smooth = 0.0  # BAM's limiter state starts at 0 (not at the first position)
        self._enable = 1.0
        super().reset()

    def set_command(self, u: dict[str, float]) -> None:
        """Hold the goal and the enable; the firmware turns them into a voltage at the next :meth:`step`."""
        self._goal = float(u.get("goal", self._goal))
        self._enable = 1.0 if u.get("enable", self._enable) else 0.0

    def firmware(self, period: float) -> float:
        """One update of the firmware's loop for a period of ``period`` s: the voltage it applies (V)."""
        p: ServoPendulumParams = self.params
        before = self._goal_smooth
        if p.goal_rate > 0.0:
            step = p.goal_rate * period
            self._goal_smooth = min(max(self._goal, self._goal_smooth - step), self._goal_smooth + step)
        else:
            self._goal_smooth = self._goal
        duty = (self._goal_smooth - float(self.data.qpos[self._q])) * self._duty_gain
        if p.ff_coulomb or p.ff_viscous:  # a friction compensator in the loop (testbed, not the firmware)
            r = (self._goal_smooth - before) / period
            sign = (r > 0.0) - (r < 0.0)
            duty += p.R / p.kt * (p.ff_coulomb * sign + p.ff_viscous * r) / p.vin
        duty = min(max(duty, -p.max_duty), p.max_duty)
        return p.vin * duty

    def drive(self, n: int = 1) -> None:
        """The firmware's update for the next ``n`` physics steps: the voltage from the angle now, held."""
        d = self.data
        d.ctrl[self._motor] = self.firmware(n * self.dt) * self._enable
        d.ctrl[self._emf] = self._enable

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
        return ServoPendulumConstants(inertia=float(m.body_mass[body]) * p.length ** 2 + float(m.dof_armature[self._d]),
                                      gravity_torque=float(m.body_mass[body]) * abs(float(m.opt.gravity[2])) * p.length,
                                      kt_over_R=float(m.actuator_gainprm[self._motor, 0]), dt=float(m.opt.timestep))
