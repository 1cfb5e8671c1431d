"""The sliding wagon of Merzouki, Cadiou & M'Sirdi 2002 (P1, Fig. 1 right).

A driven part moves at ``x1(t) = x1(0) + v1*t`` (kinematic input), a string
(spring ``k``, dash-pot ``c``) pulls the wagon of mass ``m``, a control force
``U`` acts on the wagon and friction ``F`` opposes its motion:

.. math:: m \\ddot x = k (x_1 - x) + c (\\dot x_1 - \\dot x) + U - F

(P1 eqs. 4 and 11; ``U`` enters as in eq. 19).  Signals:

============== ========= ======================================= ==================
name           unit      meaning                                 MJCF element
============== ========= ======================================= ==================
``x``          m         wagon position                          ``wagon_slide``
``v``          m/s       wagon velocity                          ``wagon_slide``
``x1``         m         driver position                         ``driver_slide``
``v1``         m/s       driver velocity                         ``driver_slide``
``spring``     N         string force ``k*rho + c*rho_dot``      ``string``
============== ========= ======================================= ==================

Command: ``U`` (N) -> actuator ``wagon_force``.  Friction joint:
``wagon_slide`` -> actuator ``wagon_friction``.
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

__all__ = ["WagonParams", "WagonConstants", "Wagon"]


@dataclass(frozen=True)
class WagonParams:
    """Physical parameters of the wagon testbed (defaults: P1 section IV)."""

    mass: float = param(1.0, unit="kg", source="P1 section IV", doc="wagon mass m", min=0.0, exclusive_min=True)
    stiffness: float = param(
        1.0, unit="N/m", source="P1 section IV", doc="string stiffness k", min=0.0, exclusive_min=True
    )
    damping: float = param(1.0, unit="N·s/m", source="P1 section IV", doc="string dash-pot c", min=0.0)
    drive_velocity: float = param(0.05, unit="m/s", source="P1 section IV (ramp 0.05 m/s)", doc="driver velocity v1")
    preload: float = param(8.0, unit="N", source="P1 section II (x1(0) = alpha0/k at breakaway)",
                           doc="string force at t = 0 (sets x1(0) = preload/k)")


@dataclass(frozen=True)
class WagonConstants:
    """Constants of the wagon read from the compiled model (for controllers and observers)."""

    m: float = constant("kg", "wagon mass (body mass of wagon)")
    k: float = constant("N/m", "string stiffness (tendon string)")
    c: float = constant("N·s/m", "string dash-pot (tendon string)")
    x1_0: float = constant("m", "driver position at t = 0 (keyframe home)")
    v1: float = constant("m/s", "driver velocity (keyframe home)")


@plants.register
class Wagon(Plant):
    """Sliding wagon (see the module docstring)."""

    model_name: ClassVar[str] = "wagon"
    Params: ClassVar[type] = WagonParams
    Constants: ClassVar[type] = WagonConstants
    joints: ClassVar[tuple[Joint, ...]] = (Joint("wagon_slide", "slide"), Joint("driver_slide", "slide"))
    commands: ClassVar[tuple[Command, ...]] = (Command("U", "wagon_force", "N", "control force on the wagon"),)
    signals: ClassVar[tuple[SignalSpec, ...]] = (
        SignalSpec("x", "m", "joint wagon_slide", "wagon position"),
        SignalSpec("v", "m/s", "joint wagon_slide", "wagon velocity"),
        SignalSpec("x1", "m", "joint driver_slide", "driver position"),
        SignalSpec("v1", "m/s", "joint driver_slide", "driver velocity"),
        SignalSpec("spring", "N", "tendon string", "string force k*rho + c*rho_dot"))
    coordinates: ClassVar[tuple[Coordinate, ...]] = (
        Coordinate("x", "wagon_slide", position="x", velocity="v", acceleration="a", unit="m", command="U"),)
    friction_joints: ClassVar[dict[str, str]] = {"wagon_slide": "wagon_friction"}
    bodies: ClassVar[tuple[str, ...]] = ("driver", "wagon")

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Set the wagon's mass, the string's stiffness and damping, and the start (the preload's stretch, the drive's
        velocity) from the parameters (P1 section IV) on ``spec``."""
        p: WagonParams = self.params
        spec.geom("wagon_geom").mass = p.mass
        t = spec.tendon("string")
        t.stiffness = [p.stiffness, 0.0, 0.0]
        t.damping = [p.damping, 0.0, 0.0]
        key = spec.key("home")
        key.qpos = [p.preload / p.stiffness, 0.0]
        key.qvel = [p.drive_velocity, 0.0]

    def post_compile(self) -> None:
        m = self.model
        self._qx = int(m.jnt_qposadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, "wagon_slide")])
        self._qx1 = int(m.jnt_qposadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, "driver_slide")])
        self._vx = int(m.jnt_dofadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, "wagon_slide")])
        self._vx1 = int(m.jnt_dofadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, "driver_slide")])
        self._x10 = float(m.key_qpos[self._id(mujoco.mjtObj.mjOBJ_KEY, "home"), self._qx1])
        self._v1 = float(m.key_qvel[self._id(mujoco.mjtObj.mjOBJ_KEY, "home"), self._vx1])

    def initial_state(self):
        k = self._id(mujoco.mjtObj.mjOBJ_KEY, "home")
        return self.model.key_qpos[k].copy(), self.model.key_qvel[k].copy()

    def driver(self, t: float) -> tuple[float, float]:
        """Driver position and velocity ``(x1(t), v1)`` (m, m/s)."""
        return self._x10 + self._v1 * t, self._v1

    def prescribe(self, t: float) -> None:
        """The driver's position and velocity at ``t``: the string's far end moving at the drive velocity."""
        x1, v1 = self.driver(t)
        self.data.qpos[self._qx1] = x1
        self.data.qvel[self._vx1] = v1

    def true_state(self) -> dict[str, float]:
        d = self.data
        return {"x": float(d.qpos[self._qx]), "v": float(d.qvel[self._vx]),
                "x1": float(d.qpos[self._qx1]), "v1": float(d.qvel[self._vx1]),
                "spring": float(d.qfrc_passive[self._vx])}

    def constants(self) -> WagonConstants:
        """:class:`WagonConstants` from the compiled model."""
        m = self.model
        mass = float(m.body_mass[self._id(mujoco.mjtObj.mjOBJ_BODY, "wagon")])
        tid = self._id(mujoco.mjtObj.mjOBJ_TENDON, "string")
        return WagonConstants(m=mass, k=float(np.ravel(m.tendon_stiffness[tid])[0]),
                              c=float(np.ravel(m.tendon_damping[tid])[0]), x1_0=self._x10, v1=self._v1)
