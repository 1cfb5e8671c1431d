"""The two-inertia rotor of Kamalizadeh 2004 (P3, section 1.2, Fig. 1.2).

The motor inertia ``J1`` and the load inertia ``J2`` turn about one axis, coupled by a belt/axle
modelled as a spring ``k1`` parallel to a damper ``b1`` (MuJoCo's fixed tendon ``axle``, length
``q2 - q1``: MuJoCo applies the coupling, not Python); the DC motor gives ``Km*u`` on ``J1``
(``u`` in volts); Coulomb friction on the motor comes from the scenario's law on ``motor_hinge``;
viscous friction ``b_1``, ``b_2`` is the hinges' damping. P3 eq. (1.1):

.. math::

    J_1 \\ddot q_1 = K_m u + k_1 (q_2 - q_1) + b_1 (\\dot q_2 - \\dot q_1)
    - \\beta_1 \\dot q_1 - F_{fric}\\,\\mathrm{sgn}(\\dot q_1)

    J_2 \\ddot q_2 = -k_1 (q_2 - q_1) - b_1 (\\dot q_2 - \\dot q_1) - \\beta_2 \\dot q_2

(``beta_1``, ``beta_2`` the report's viscous ``b_1``, ``b_2``). Signals: ``q1``, ``w1`` (motor angle
and rate, encoder 1), ``q2``, ``w2`` (load, encoder 2). Command ``u`` (V) -> actuator ``motor``.

P3 lost its identified values: every default is assumed for a laboratory setup of this kind
(``models/rotor/README.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from ..params import param
from ..registry import plants
from .base import Plant
from .contract import Command, Coordinate, Joint, SignalSpec, constant
from .linearize import linearize

__all__ = ["RotorParams", "RotorConstants", "Rotor", "STATE", "transfer_function"]

STATE = ("q1", "q2", "w1", "w2")
"""P3's state ``x = [q1, q2, q1_d, q2_d]`` (measured part ``x_m = [q1, q2]``, unmeasured ``x_u``)."""

_LAB = "assumed: P3's identified values are lost; "


@dataclass(frozen=True)
class RotorParams:
    """Physical parameters of the two-inertia rotor (all assumed, see the model README)."""

    J1: float = param(2e-3, unit="kg·m^2", source=_LAB + "a DC motor's rotor with its pulley and a flywheel",
                      doc="motor inertia J1", min=0.0, exclusive_min=True)
    J2: float = param(4e-3, unit="kg·m^2", source=_LAB + "a 20 cm, 0.8 kg load disc", doc="load inertia J2", min=0.0,
                      exclusive_min=True)
    k1: float = param(0.2, unit="N·m/rad", source=_LAB + "a flexible belt/axle: resonance at 1.95 Hz, near the "
                      "closed loop's poles at -10 1/s so that the coupling matters",
                      doc="coupling stiffness k1", min=0.0, exclusive_min=True)
    b1: float = param(2e-3, unit="N·m·s/rad", source=_LAB + "a lightly damped coupling (damping ratio 0.04)",
                      doc="coupling damping b1", min=0.0)
    beta1: float = param(5e-3, unit="N·m·s/rad", source=_LAB + "motor bearing and back-EMF",
                         doc="motor viscous friction (P3's b_1)", min=0.0)
    beta2: float = param(2e-3, unit="N·m·s/rad", source=_LAB + "load bearing", doc="load viscous friction (P3's b_2)",
                         min=0.0)
    Km: float = param(0.1, unit="N·m/V", source=_LAB + "motor torque constant times the amplifier's gain",
                      doc="torque per volt Km", min=0.0, exclusive_min=True)
    u_max: float = param(10.0, unit="V", source="assumed: a +-10 V D/A", doc="input limit", min=0.0, exclusive_min=True)
    q1_0: float = param(0.0, unit="rad", source="scenario", doc="initial motor angle")
    q2_0: float = param(0.0, unit="rad", source="scenario", doc="initial load angle")


@dataclass(frozen=True)
class RotorConstants:
    """Constants read from the compiled model (for controllers and observers)."""

    A: tuple = constant("1/s^2, 1/s", "continuous linearisation, state STATE (finite differences of qacc from "
                        "mj_forward, friction laws off)")
    B: tuple = constant("per V", "input column of the linearisation")
    state: tuple = constant("", "names of the state (STATE)")
    positions: tuple = constant("", "measured position signals (q1, q2)")
    position_map: tuple = constant("", "state positions = position_map @ measured positions (identity)")
    input_gain: float = constant("N·m/V", "torque per volt (gear of actuator motor)")
    u_max: float = constant("V", "input limit (ctrlrange of actuator motor)")


@plants.register
class Rotor(Plant):
    """Two-inertia rotor (see the module docstring)."""

    model_name: ClassVar[str] = "rotor"
    Params: ClassVar[type] = RotorParams
    Constants: ClassVar[type] = RotorConstants
    joints: ClassVar[tuple[Joint, ...]] = (Joint("motor_hinge", "hinge"), Joint("load_hinge", "hinge"))
    commands: ClassVar[tuple[Command, ...]] = (Command("u", "motor", "V", "motor input voltage"),)
    signals: ClassVar[tuple[SignalSpec, ...]] = (
        SignalSpec("q1", "rad", "joint motor_hinge", "motor angle (encoder 1)"),
        SignalSpec("w1", "rad/s", "joint motor_hinge", "motor rate"),
        SignalSpec("q2", "rad", "joint load_hinge", "load angle (encoder 2)"),
        SignalSpec("w2", "rad/s", "joint load_hinge", "load rate"))
    coordinates: ClassVar[tuple[Coordinate, ...]] = (
        Coordinate("q1", "motor_hinge", position="q1", velocity="w1", acceleration="alpha1", unit="rad", command="u"),
        Coordinate("q2", "load_hinge", position="q2", velocity="w2", acceleration="alpha2", unit="rad"))
    friction_joints: ClassVar[dict[str, str]] = {"motor_hinge": "motor_friction"}
    bodies: ClassVar[tuple[str, ...]] = ("motor", "load")

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Set the two rotors' inertias, the belt's stiffness and damping and the motor's gain from the parameters (P3)
        on ``spec``."""
        p: RotorParams = self.params
        for body, J in (("motor", p.J1), ("load", p.J2)):
            spec.body(body).inertia = [J, J, J]  # about the z axis J; the others do not move
        spec.joint("motor_hinge").damping = [p.beta1, 0.0, 0.0]
        spec.joint("load_hinge").damping = [p.beta2, 0.0, 0.0]
        axle = spec.tendon("axle")
        axle.stiffness = [p.k1, 0.0, 0.0]
        axle.damping = [p.b1, 0.0, 0.0]
        motor = spec.actuator("motor")
        motor.gear = [p.Km, 0, 0, 0, 0, 0]
        motor.ctrlrange = [-p.u_max, p.u_max]

    def post_compile(self) -> None:
        m = self.model
        ids = [self._id(mujoco.mjtObj.mjOBJ_JOINT, j) for j in ("motor_hinge", "load_hinge")]
        self._q = [int(m.jnt_qposadr[i]) for i in ids]
        self._d = [int(m.jnt_dofadr[i]) for i in ids]

    def initial_state(self):
        qpos, qvel = np.zeros(self.model.nq), np.zeros(self.model.nv)
        qpos[self._q] = [self.params.q1_0, self.params.q2_0]
        return qpos, qvel

    def true_state(self) -> dict[str, float]:
        qp, qv = self.data.qpos, self.data.qvel
        (a, b), (c, e) = self._q, self._d
        return {"q1": float(qp[a]), "w1": float(qv[c]), "q2": float(qp[b]), "w2": float(qv[e])}

    def linearization(self, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
        """Continuous ``(A, B)`` in P3's state (:data:`STATE`) and ``u`` (V): finite differences of ``qacc``
        (:func:`~.linearize.linearize`), the friction actuator removed (the Coulomb term is not linear)."""
        return linearize(self, ("motor_hinge", "load_hinge"), "motor", eps=eps)

    def constants(self) -> RotorConstants:
        A, B = self.linearization()
        m = self.model
        aid = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "motor")
        return RotorConstants(A=tuple(map(tuple, A)), B=tuple(B), state=STATE, positions=("q1", "q2"),
                              position_map=((1.0, 0.0), (0.0, 1.0)), input_gain=float(m.actuator_gear[aid, 0]),
                              u_max=float(m.actuator_ctrlrange[aid, 1]))


def transfer_function(p: RotorParams) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (descending powers of s) of P3 eq. (1.2), ``u -> q1``:

    ``Km (J2 s^2 + b2f s + k1) / (J1 J2 s^4 + (J1 b2f + J2 b1f) s^3 + ((J1 + J2) k1 + b1f b2f - b1^2) s^2
    + (k1 (b1f + b2f) - 2 b1 k1) s)``, with ``b1f = b1 + beta1``, ``b2f = b1 + beta2``.
    """
    b1f, b2f = p.b1 + p.beta1, p.b1 + p.beta2
    num = p.Km * np.array([p.J2, b2f, p.k1])
    den = np.array([p.J1 * p.J2, p.J1 * b2f + p.J2 * b1f, (p.J1 + p.J2) * p.k1 + b1f * b2f - p.b1 ** 2,
                    p.k1 * (b1f + b2f) - 2 * p.b1 * p.k1, 0.0])
    return num, den
