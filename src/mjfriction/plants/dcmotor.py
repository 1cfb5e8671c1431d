"""Direct-drive brush DC motor of Leonard & Krishnaprasad (P4 section 4).

P4 eq. (5): ``thdd + c1*thd = -c2*Tf + c3*u``. Written physically, with rotor
inertia ``J``, viscous plus back-EMF damping ``b`` and motor constant ``K``
(N·m per volt of amplifier input, quasi-static electrics):

.. math:: J \\ddot\\theta = -b \\dot\\theta - T_f + K u + T_r(\\theta)

so ``c1 = b/J``, ``c2 = 1/J``, ``c3 = K/J``. ``T_r`` is the torque ripple, a
position-dependent torque that P4 names as the cause of Table 2:
``T_r = A_r*sin(N_r*theta + phi_r)``. It is imposed through
``qfrc_applied`` before every physics step, from the position at the start
of that step.

The paper does not give c1, c2 or c3. ``J`` is calibrated so that the PID
benchmark lands near Table 1's PID column (README, "The DC motor testbed");
``b`` and ``K`` are assumed. The choice of ``K`` does not change any result,
because every controller divides by the same ``c3``; it only sets the scale of
``u`` in volts.

Signals:

============== ========= ================================================
name           unit      meaning
============== ========= ================================================
``x``          rad       rotor angle ``theta_p`` (``rotor_hinge``)
``v``          rad/s     rotor velocity
``ripple``     N·m       torque ripple applied in the last step
============== ========= ================================================

Command: ``u`` (V) -> actuator ``motor``, saturated at ``voltage_limit``.
Friction joint: ``rotor_hinge`` -> actuator ``rotor_friction``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from ..injection import periodic_torque
from ..params import param
from ..registry import plants
from .base import Plant
from .contract import Command, Coordinate, Joint, SignalSpec, constant

__all__ = ["DCMotorParams", "DCMotorConstants", "DCMotor", "LBF_IN"]

LBF_IN = 0.1129848290276167
"""1 lbf·in in N·m (P4 quotes friction in lbf·in)."""


@dataclass(frozen=True)
class DCMotorParams:
    """Physical parameters of the P4 motor (see the module docstring for what is calibrated or assumed)."""

    inertia: float = param(0.008, unit="kg·m^2", min=0.0, exclusive_min=True,
                           source="calibrated (README): P4 gives no c2 = 1/J; J sets the PID benchmark near Table 1",
                           doc="rotor + load inertia J")
    damping: float = param(0.015, unit="N·m·s/rad", min=0.0,
                           source="assumed: viscous + back-EMF, c1 = b/J = 1.9 1/s with J = 0.008, "
                                  "small against the 50 Hz loop",
                           doc="viscous damping b (P4's c1 includes viscous friction)")
    motor_constant: float = param(0.1, unit="N·m/V", min=0.0, exclusive_min=True,
                                  source="assumed: only scales u (controllers divide by c3 = K/J)",
                                  doc="torque per volt of input K")
    voltage_limit: float = param(10.0, unit="V", min=0.0, exclusive_min=True,
                                 source="assumed: +-10 V amplifier input, peak torque 1 N·m = 12 x kinetic friction",
                                 doc="input saturation |u| <= u_max")
    ripple_amplitude: float = param(0.0732, unit="N·m", min=0.0,
                                    source="calibrated (mjfriction p4-calibrate, docs/p4-motor.md): fitted with N_r, "
                                           "phi_r and the delay to P4 Table 1's PID column and Table 2's spread; "
                                           "P4 names the ripple but does not size it",
                                    doc="torque ripple amplitude A_r")
    ripple_periods: float = param(60.0, unit="1/rev", min=0.0,
                                  source="calibrated, as ripple_amplitude (whole numbers 1-72 searched)",
                                  doc="ripple periods per revolution N_r")
    ripple_phase: float = param(2.322, unit="rad", source="calibrated, as ripple_amplitude",
                                doc="ripple phase phi_r")
    initial_position: float = param(0.0, unit="rad", source="P4 Tables 1, 2 (0 rad; 15 others in Table 2)",
                                    doc="rotor angle at t = 0")


@dataclass(frozen=True)
class DCMotorConstants:
    """Constants of P4 eq. (5) read from the compiled model (for controllers and observers)."""

    J: float = constant("kg·m^2", "rotor inertia (body inertia + armature of rotor_hinge)")
    b: float = constant("N·m·s/rad", "damping of rotor_hinge")
    K: float = constant("N·m/V", "gear of actuator motor")
    c1: float = constant("1/s", "c1 = b/J (P4 eq. 5)")
    c2: float = constant("1/(kg·m^2)", "c2 = 1/J (P4 eq. 5)")
    c3: float = constant("rad/(s^2·V)", "c3 = K/J (P4 eq. 5)")
    u_max: float = constant("V", "control range of actuator motor")


@plants.register
class DCMotor(Plant):
    """Direct-drive DC motor (see the module docstring)."""

    model_name: ClassVar[str] = "dcmotor"
    Params: ClassVar[type] = DCMotorParams
    Constants: ClassVar[type] = DCMotorConstants
    joints: ClassVar[tuple[Joint, ...]] = (Joint("rotor_hinge", "hinge"),)
    commands: ClassVar[tuple[Command, ...]] = (Command("u", "motor", "V", "amplifier input voltage"),)
    signals: ClassVar[tuple[SignalSpec, ...]] = (
        SignalSpec("x", "rad", "joint rotor_hinge", "rotor angle theta_p"),
        SignalSpec("v", "rad/s", "joint rotor_hinge", "rotor velocity"),
        SignalSpec("ripple", "N·m", "qfrc_applied of rotor_hinge", "torque ripple T_r(theta)"))
    coordinates: ClassVar[tuple[Coordinate, ...]] = (
        Coordinate("x", "rotor_hinge", position="x", velocity="v", acceleration="a", unit="rad", command="u"),)
    friction_joints: ClassVar[dict[str, str]] = {"rotor_hinge": "rotor_friction"}
    bodies: ClassVar[tuple[str, ...]] = ("rotor",)

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Set the rotor's inertia, the hinge's damping, the motor's gain and voltage range from the parameters (P4 eq.
        5) on ``spec``."""
        p: DCMotorParams = self.params
        body = spec.body("rotor")
        body.inertia = [p.inertia / 2, p.inertia / 2, p.inertia]
        spec.joint("rotor_hinge").damping = [p.damping, 0.0, 0.0]
        a = spec.actuator("motor")
        a.gear = [p.motor_constant, 0, 0, 0, 0, 0]
        a.ctrlrange = [-p.voltage_limit, p.voltage_limit]

    def post_compile(self) -> None:
        j = self._id(mujoco.mjtObj.mjOBJ_JOINT, "rotor_hinge")
        self._q = int(self.model.jnt_qposadr[j])
        self._dof = int(self.model.jnt_dofadr[j])

    def initial_state(self):
        qpos = np.zeros(self.model.nq)
        qpos[self._q] = self.params.initial_position
        return qpos, np.zeros(self.model.nv)

    def ripple(self, theta: float) -> float:
        """Torque ripple ``A_r*sin(N_r*theta + phi_r)`` (N·m)."""
        p = self.params
        return periodic_torque(p.ripple_amplitude, p.ripple_periods, p.ripple_phase, theta)

    def periodic_torques(self):
        """The ripple, a periodic torque: written into ``qfrc_applied`` at every step (``Plant.step``)."""
        p = self.params
        if p.ripple_amplitude == 0.0:
            return []
        return [("rotor_hinge", p.ripple_amplitude, p.ripple_periods, p.ripple_phase)]

    def true_state(self) -> dict[str, float]:
        d = self.data
        return {"x": float(d.qpos[self._q]), "v": float(d.qvel[self._dof]),
                "ripple": float(d.qfrc_applied[self._dof])}

    def constants(self) -> DCMotorConstants:
        """:class:`DCMotorConstants`: ``c1``, ``c2``, ``c3`` of P4 eq. (5), and ``J``, ``b``, ``K``, ``u_max``."""
        m = self.model
        J = float(m.body_inertia[self._id(mujoco.mjtObj.mjOBJ_BODY, "rotor"), 2]) + float(m.dof_armature[self._dof])
        b = float(np.ravel(m.dof_damping[self._dof])[0])
        a = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "motor")
        K = float(m.actuator_gear[a, 0])
        return DCMotorConstants(J=J, b=b, K=K, c1=b / J, c2=1.0 / J, c3=K / J, u_max=float(m.actuator_ctrlrange[a, 1]))
