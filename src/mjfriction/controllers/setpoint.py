"""Set-point pass-through for plants that close their own position loop (a hobby servo's firmware).

Every control period each tracked coordinate's command is its desired position, ``u_i = q_{d,i}``; the
commands that drive no tracked coordinate (the servo's torque enable) are held at ``others``. This is the
command a user sends a position-controlled servo; the loop that tracks it is the plant's (e.g.
:class:`~mjfriction.plants.servo_pendulum.ServoPendulum`'s firmware).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import param
from ..registry import controllers
from .base import Controller

__all__ = ["SetpointParams", "Setpoint"]


@dataclass(frozen=True)
class SetpointParams:
    """What the commands that track no coordinate hold."""

    others: float = param(1.0, unit="the command's", source="assumed: 1, a servo's torque enabled",
                          doc="value of every command that drives no tracked coordinate")


@controllers.register(params=SetpointParams)
class Setpoint(Controller):
    """See the module docstring."""

    name = "setpoint"
    needs_driven_coordinates = True

    def __init__(self, params: SetpointParams, constants, period: float, resolutions=None, input_delay: float = 0.0,
                 *, contract):
        self.coords = contract.coordinates
        self.command_units = contract.command_units
        self.others = float(params.others)

    def step(self, t, y, r, estimate):
        """Each tracked coordinate's command is its reference in ``r`` (a set-point for a plant with its own loop, the
        servo's firmware); the other commands ``others``."""
        u = {name: self.others for name in self.command_units}
        for c in self.coords:
            u[c.command] = float(r.get(c.keys[0], 0.0))
        return u
