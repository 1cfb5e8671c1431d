"""The cart-on-rail double inverted pendulum of Fang, Chen & Cheang 2001 (P2, Fig. 1).

A cart (mass ``M``) slides on a 0.75 m rail between two end stops (MuJoCo
contacts), driven through a belt by a DC motor: force ``Ka*u`` with ``u`` the
amplifier input in volts. Link 1 (mass ``m1``, centre of mass ``l1`` above
its hinge, inertia ``I1`` about it, length ``L1``) hinges on the cart, link 2
(``m2``, ``l2``, ``I2``) at the top of link 1. P2 eq. (1):

.. math:: F(q)\\ddot q + G(q, \\dot q)\\dot q + H(q) = L(q, u)

with ``q = (x, th1, th2)``, absolute link angles from the upright, positive
towards +x. Viscous friction (and the motor's back-EMF on the cart) is the
joints' damping ``c0`` (cart), ``c1`` (hinge 1, on ``th1_d``), ``c2``
(hinge 2, on the relative rate ``th2_d - th1_d``), as in P2's ``G``; Coulomb
friction on each joint comes from the scenario's ``[friction.<joint>]`` law
(P2's ``L``; the joints are ``cart_slide``, ``hinge1``, ``hinge2``).

Signals:

============== ======= =========================================== ==================
name           unit    meaning                                     MJCF element
============== ======= =========================================== ==================
``x``          m       cart position                               ``cart_slide``
``v``          m/s     cart velocity                               ``cart_slide``
``th1``        rad     lower link angle (absolute)                 ``hinge1``
``w1``         rad/s   its rate                                    ``hinge1``
``phi``        rad     upper link angle relative to the lower one  ``hinge2``
               (what P2's potentiometer measures)
``phi_v``      rad/s   its rate                                    ``hinge2``
``th2``        rad     upper link angle (absolute, ``th1 + phi``)  ``hinge1 + hinge2``
``w2``         rad/s   its rate                                    ``hinge1 + hinge2``
============== ======= =========================================== ==================

Command: ``u`` (V) -> actuator ``cart_motor`` (gear ``Ka``, limited to
``u_max``). The defaults are identified from P2's printed linearisation
(``models/pendulum/README.md``, :mod:`mjfriction.papers.p2.identification`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np

from ..errors import ConfigError
from ..params import param
from ..registry import plants
from .base import Plant
from .contract import Command, Coordinate, Joint, SignalSpec, constant
from .linearize import linearize

__all__ = ["PendulumParams", "PendulumConstants", "Pendulum", "STATE"]

STATE = ("x", "th1", "th2", "v", "w1", "w2")
"""P2's state vector ``[cart, th1, th2, cart_d, th1_d, th2_d]`` (absolute link angles)."""

_FIT = "identified: fit to P2's printed A, B (python -m mjfriction.papers.p2.identification)"
_SCALE = ("assumed: P2's A, B fix every lumped parameter up to one common scale, set by M0 = 2 kg (a cart with its "
          "belt-drive motor's reflected inertia); with 1 kg the LQR's push at P2's x(0) (1.75 N) could not break the "
          "cart away from its 2.5 N Coulomb level, where P2 Fig. 2 shows it moving (3.5 N at 2 kg)")


@dataclass(frozen=True)
class PendulumParams:
    """Physical parameters of the double inverted pendulum (defaults: identified, see the model README)."""

    cart_mass: float = param(1.539353241, unit="kg", source=f"{_FIT}; M = M0 - m1 - m2 with M0 = 2 kg ({_SCALE})",
                             doc="cart mass M (belt and rotor inertia reflected onto the cart included)",
                             min=0.0, exclusive_min=True)
    link1_mass: float = param(0.3, unit="kg", source="assumed: an aluminium link with its hinge hardware and the "
                              "upper potentiometer; any m1 with I1 > 0 (m1 > 0.16 kg) realises the same lumped values",
                              doc="lower link mass m1", min=0.0, exclusive_min=True)
    link1_length: float = param(0.3171168248, unit="m", source=f"{_FIT}; L1 = (m2 l2 L1)/(m2 l2)",
                                doc="lower link length L1 (hinge to hinge)", min=0.0, exclusive_min=True)
    link1_com: float = param(0.131777281, unit="m", source=f"{_FIT}; l1 = (a1 - m2 L1)/m1",
                             doc="lower link centre of mass above its hinge l1", min=0.0, exclusive_min=True)
    link1_inertia: float = param(0.004702475916, unit="kg·m^2", source=f"{_FIT}; I1 = b1 - m1 l1^2 - m2 L1^2",
                                 doc="lower link inertia about its centre of mass I1", min=0.0, exclusive_min=True)
    link2_mass: float = param(0.1606467587, unit="kg", source=f"{_FIT}; a uniform rod (assumed): m2 = 2 a2/l",
                              doc="upper link mass m2", min=0.0, exclusive_min=True)
    link2_length: float = param(0.3221160306, unit="m", source=f"{_FIT}; a uniform rod (assumed): l = 1.5 b2/a2",
                                doc="upper link length (drawing and l2 = half of it)", min=0.0, exclusive_min=True)
    link2_com: float = param(0.1610580153, unit="m", source=f"{_FIT}; l2 = a2/m2",
                             doc="upper link centre of mass above its hinge l2", min=0.0, exclusive_min=True)
    link2_inertia: float = param(0.001389042068, unit="kg·m^2", source=f"{_FIT}; I2 = b2 - m2 l2^2 (= m2 l^2/12)",
                                 doc="upper link inertia about its centre of mass I2", min=0.0, exclusive_min=True)
    cart_damping: float = param(12.58236011, unit="N·s/m", source=f"{_FIT} (P2's c0: viscous + back-EMF)",
                                doc="cart viscous coefficient c0", min=0.0)
    hinge1_damping: float = param(0.001337959357, unit="N·m·s/rad", source=f"{_FIT} (P2's c1)",
                                  doc="lower hinge viscous coefficient c1", min=0.0)
    hinge2_damping: float = param(0.0006594416277, unit="N·m·s/rad", source=f"{_FIT} (P2's c2)",
                                  doc="upper hinge viscous coefficient c2", min=0.0)
    input_gain: float = param(5.640786339, unit="N/V", source=f"{_FIT} (P2's Ka)", doc="force on the cart per volt Ka",
                              min=0.0, exclusive_min=True)
    u_max: float = param(10.0, unit="V", source="P2 section II (12-bit bipolar D/A, +-10 V)",
                         doc="amplifier input limit", min=0.0, exclusive_min=True)
    gravity: float = param(9.81, unit="m/s^2", source="assumed: standard gravity (the fit uses 9.81)",
                           doc="gravity g", min=0.0)
    rail_length: float = param(0.75, unit="m", source="P2 section II", doc="rail length between the end stops",
                               min=0.2)
    x0: float = param(0.15, unit="m", source="P2 section III.C (x(0) = [0.15 0 0 0 0 0])", doc="initial cart position")
    th1_0: float = param(0.0, unit="rad", source="P2 section III.C", doc="initial lower link angle")
    th2_0: float = param(0.0, unit="rad", source="P2 section III.C", doc="initial upper link angle (absolute)")

    def validate(self, prefix: str) -> None:
        """Refuse a cart start outside the rail's stops (``prefix``: the table's key in messages)."""
        half = self.rail_length / 2 - _CART_HALF
        if abs(self.x0) >= half:
            raise ConfigError(f"{prefix}.x0", f"a cart position inside the stops (|x0| < {half:g} m)", got=self.x0,
                              has_got=True)


_CART_HALF = 0.05  # m, half the cart's length (models/pendulum/pendulum.xml, cart_geom)
_STOP_HALF = 0.02  # m, half an end stop's thickness


@dataclass(frozen=True)
class PendulumConstants:
    """Constants read from the compiled model (for controllers and observers)."""

    A: tuple = constant("1/s^2, 1/s", "continuous linearisation at the upright, state STATE (finite differences "
                        "of qacc from mj_forward, friction laws off)")
    B: tuple = constant("per V", "input column of the linearisation")
    state: tuple = constant("", "names of the state (STATE)")
    positions: tuple = constant("", "measured position signals (x, th1, phi)")
    position_map: tuple = constant("", "state positions = position_map @ measured positions (th2 = th1 + phi)")
    input_gain: float = constant("N/V", "force on the cart per volt (gear of cart_motor)")
    u_max: float = constant("V", "amplifier input limit (ctrlrange of cart_motor)")
    mass_total: float = constant("kg", "M + m1 + m2 (body masses)")


@plants.register
class Pendulum(Plant):
    """Double inverted pendulum on a cart (see the module docstring)."""

    model_name: ClassVar[str] = "pendulum"
    Params: ClassVar[type] = PendulumParams
    Constants: ClassVar[type] = PendulumConstants
    joints: ClassVar[tuple[Joint, ...]] = (Joint("cart_slide", "slide"), Joint("hinge1", "hinge"),
                                          Joint("hinge2", "hinge"))
    commands: ClassVar[tuple[Command, ...]] = (Command("u", "cart_motor", "V", "amplifier input of the cart's motor"),)
    signals: ClassVar[tuple[SignalSpec, ...]] = (
        SignalSpec("x", "m", "joint cart_slide", "cart position"),
        SignalSpec("v", "m/s", "joint cart_slide", "cart velocity"),
        SignalSpec("th1", "rad", "joint hinge1", "lower link angle from the upright"),
        SignalSpec("w1", "rad/s", "joint hinge1", "lower link rate"),
        SignalSpec("phi", "rad", "joint hinge2", "upper link angle relative to the lower link"),
        SignalSpec("phi_v", "rad/s", "joint hinge2", "relative rate of the upper link"),
        SignalSpec("th2", "rad", "joints hinge1 + hinge2", "upper link angle from the upright"),
        SignalSpec("w2", "rad/s", "joints hinge1 + hinge2", "upper link rate"))
    coordinates: ClassVar[tuple[Coordinate, ...]] = (
        Coordinate("x", "cart_slide", position="x", velocity="v", acceleration="a", unit="m", command="u"),
        Coordinate("th1", "hinge1", position="th1", velocity="w1", acceleration="alpha1", unit="rad"),
        Coordinate("th2", "hinge2", position="th2", velocity="w2", acceleration="alpha2", unit="rad"))
    friction_joints: ClassVar[dict[str, str]] = {"cart_slide": "cart_friction", "hinge1": "hinge1_friction",
                                                 "hinge2": "hinge2_friction"}
    bodies: ClassVar[tuple[str, ...]] = ("cart", "link1", "link2", "link2_tip")

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Set gravity, the cart's mass, the links' masses, centres, inertias and lengths, the joints' damping, the
        motor's gain and range and the rail's stops from the parameters (P2) on ``spec``."""
        p: PendulumParams = self.params
        spec.option.gravity = [0.0, 0.0, -p.gravity]
        cart = spec.body("cart")
        cart.mass = p.cart_mass
        for name, mass, com, inertia, length in (("link1", p.link1_mass, p.link1_com, p.link1_inertia,
                                                  p.link1_length),
                                                 ("link2", p.link2_mass, p.link2_com, p.link2_inertia,
                                                  p.link2_length)):
            b = spec.body(name)
            b.mass, b.ipos = mass, [0.0, 0.0, com]
            b.inertia = [inertia, inertia, 1e-5]  # about y the link's I; about its own axis a thin rod
            spec.geom(f"{name}_geom").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, length]
        spec.body("link2").pos = [0.0, 0.0, p.link1_length]
        spec.body("link2_tip").pos = [0.0, 0.0, p.link2_length]
        for joint, c in (("cart_slide", p.cart_damping), ("hinge1", p.hinge1_damping), ("hinge2", p.hinge2_damping)):
            spec.joint(joint).damping = [c, 0.0, 0.0]
        motor = spec.actuator("cart_motor")
        motor.gear = [p.input_gain, 0, 0, 0, 0, 0]
        motor.ctrlrange = [-p.u_max, p.u_max]
        face = p.rail_length / 2 + _STOP_HALF
        spec.geom("stop_left").pos = [-face, 0.0, 0.0]
        spec.geom("stop_right").pos = [face, 0.0, 0.0]
        spec.geom("rail").size = [face, 0.01, 0.005]

    def post_compile(self) -> None:
        m = self.model
        ids = [self._id(mujoco.mjtObj.mjOBJ_JOINT, j) for j in ("cart_slide", "hinge1", "hinge2")]
        self._q = [int(m.jnt_qposadr[i]) for i in ids]
        self._d = [int(m.jnt_dofadr[i]) for i in ids]

    def initial_state(self):
        p: PendulumParams = self.params
        qpos, qvel = np.zeros(self.model.nq), np.zeros(self.model.nv)
        qpos[self._q] = [p.x0, p.th1_0, p.th2_0 - p.th1_0]
        return qpos, qvel

    def true_state(self) -> dict[str, float]:
        qp, qv = self.data.qpos, self.data.qvel
        qx, q1, q2 = self._q
        dx, d1, d2 = self._d
        th1, phi, w1, phi_v = float(qp[q1]), float(qp[q2]), float(qv[d1]), float(qv[d2])
        return {"x": float(qp[qx]), "v": float(qv[dx]), "th1": th1, "w1": w1, "phi": phi, "phi_v": phi_v,
                "th2": th1 + phi, "w2": w1 + phi_v}

    def state_vector(self) -> np.ndarray:
        """P2's state ``[x, th1, th2, v, w1, w2]`` (:data:`STATE`) now."""
        s = self.true_state()
        return np.array([s[n] for n in STATE])

    def set_state(self, x: np.ndarray) -> None:
        """Put the plant in P2's state ``x`` (:data:`STATE`) and run the forward pass."""
        qx, q1, q2 = self._q
        dx, d1, d2 = self._d
        d = self.data
        d.qpos[qx], d.qpos[q1], d.qpos[q2] = x[0], x[1], x[2] - x[1]
        d.qvel[dx], d.qvel[d1], d.qvel[d2] = x[3], x[4], x[5] - x[4]
        mujoco.mj_forward(self.model, d)

    def linearization(self, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
        """Continuous ``(A, B)`` at the upright, in P2's state (:data:`STATE`) and the command ``u`` (V).

        :func:`~.linearize.linearize`: central finite differences (step ``eps``) of ``qacc`` from
        ``mj_forward`` on a copy of the compiled model without its friction actuators (P2 section III.B:
        "the Coulomb frictional terms are not linearizable, they are neglected"); the joints' damping (the
        viscous terms) is in. MuJoCo's coordinates (cart, th1, phi) are mapped to P2's (cart, th1,
        th2 = th1 + phi).
        """
        p: PendulumParams = self.params
        # the cart's position does not enter the dynamics away from the stops: linearised at x0
        return linearize(self, ("cart_slide", "hinge1", "hinge2"), "cart_motor", q0=(p.x0, 0.0, 0.0),
                         T=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0)), eps=eps)

    def constants(self) -> PendulumConstants:
        """:class:`PendulumConstants` from the compiled model."""
        A, B = self.linearization()
        m = self.model
        aid = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "cart_motor")
        bodies = [self._id(mujoco.mjtObj.mjOBJ_BODY, b) for b in ("cart", "link1", "link2")]
        return PendulumConstants(
            A=tuple(map(tuple, A)), B=tuple(B), state=STATE, positions=("x", "th1", "phi"),
            position_map=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0)),
            input_gain=float(m.actuator_gear[aid, 0]), u_max=float(m.actuator_ctrlrange[aid, 1]),
            mass_total=float(sum(m.body_mass[b] for b in bodies)))
