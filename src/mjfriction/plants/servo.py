"""The servo mass of P0 (a simple servo-mechanism with Karnopp friction, Fig. 2).

One mass ``m`` on a slide joint, the applied force ``Fe`` (N) from the actuator ``force``, friction from the
scenario's law on ``mass_slide`` (P0: Karnopp, Fc = 6 N, Fs = 25 N, dv = 0.02 m/s): ``m ydd = Fe - Ff``.
Signals: ``x`` (m) and ``v`` (m/s). Command ``F`` (N).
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

__all__ = ["ServoParams", "ServoConstants", "Servo"]


@dataclass(frozen=True)
class ServoParams:
    """Physical parameters of the servo mass (P0 section 4)."""

    mass: float = param(2.0, unit="kg", source="P0 section 4 (m = 2 kg)", doc="moving mass m", min=0.0,
                        exclusive_min=True)
    x0: float = param(0.0, unit="m", source="scenario", doc="initial position")


@dataclass(frozen=True)
class ServoConstants:
    """Constants read from the compiled model."""

    m: float = constant("kg", "body mass of mass")


@plants.register
class Servo(Plant):
    """The servo mass (see the module docstring)."""

    model_name: ClassVar[str] = "servo"
    Params: ClassVar[type] = ServoParams
    Constants: ClassVar[type] = ServoConstants
    joints: ClassVar[tuple[Joint, ...]] = (Joint("mass_slide", "slide"),)
    commands: ClassVar[tuple[Command, ...]] = (Command("F", "force", "N", "applied force Fe"),)
    signals: ClassVar[tuple[SignalSpec, ...]] = (
        SignalSpec("x", "m", "joint mass_slide", "position y"),
        SignalSpec("v", "m/s", "joint mass_slide", "velocity y_dot"))
    coordinates: ClassVar[tuple[Coordinate, ...]] = (
        Coordinate("x", "mass_slide", position="x", velocity="v", acceleration="a", unit="m", command="F"),)
    friction_joints: ClassVar[dict[str, str]] = {"mass_slide": "mass_friction"}
    bodies: ClassVar[tuple[str, ...]] = ("mass",)

    def edit_spec(self, spec: mujoco.MjSpec) -> None:
        """Set the servo's mass from the parameters (P0) on ``spec``."""
        spec.body("mass").mass = self.params.mass

    def post_compile(self) -> None:
        j = self._id(mujoco.mjtObj.mjOBJ_JOINT, "mass_slide")
        self._q, self._d = int(self.model.jnt_qposadr[j]), int(self.model.jnt_dofadr[j])

    def initial_state(self):
        m = self.model
        qpos, qvel = np.zeros(m.nq), np.zeros(m.nv)
        qpos[self._q] = self.params.x0
        return qpos, qvel

    def true_state(self) -> dict[str, float]:
        return {"x": float(self.data.qpos[self._q]), "v": float(self.data.qvel[self._d])}

    def constants(self) -> ServoConstants:
        return ServoConstants(m=float(self.model.body_mass[self._id(mujoco.mjtObj.mjOBJ_BODY, "mass")]))
