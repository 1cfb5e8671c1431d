"""PD (optionally PID) control of every tracked coordinate of any plant, one command per coordinate.

For each tracked coordinate ``i`` with its drive (the command on its joint,
from the plant's contract):

.. math:: u_i = k_{p,i} (q_{d,i} - q_i) + k_{d,i} (\\dot q_{d,i} - \\dot q_i) + k_{i,i} \\int (q_{d,i} - q_i)\\,dt

(the textbook independent-joint PD of robot manipulators, e.g. Spong,
Hutchinson & Vidyasagar, *Robot Modeling and Control*, 2006, eq. 8.11, with
an optional integral term), in the drive's own units; the integral is a
forward-Euler sum at the control period. There is no friction or gravity
compensation: this is the uncompensated baseline a friction compensator is
judged against. A gain array has one value per tracked coordinate, or one
value for all of them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError
from ..params import param
from ..registry import controllers
from .base import Controller

__all__ = ["JointPDParams", "JointPD"]


@dataclass(frozen=True)
class JointPDParams:
    """Gains of the independent-joint PD(+I) law (one per tracked coordinate, or one for all)."""

    kp: tuple[float, ...] = param((20.0,), unit="command unit per coordinate unit (N·m/rad, N/m)", min=0.0,
                                  source="assumed: example gains for the shipped 2-link arm (docs/plants.md, 'Any MJCF "
                                         "model')", doc="proportional gains")
    kd: tuple[float, ...] = param((2.0,), unit="command unit per coordinate unit/s", min=0.0,
                                  source="assumed: example gains for the shipped 2-link arm", doc="derivative gains")
    ki: tuple[float, ...] = param((0.0,), unit="command unit per coordinate unit·s", min=0.0,
                                  source="assumed: 0, a PD", doc="integral gains")

    def validate(self, prefix: str) -> None:
        """Refuse an empty gain array (``prefix``: the table's key in messages)."""
        for name in ("kp", "kd", "ki"):
            if not getattr(self, name):
                raise ConfigError(f"{prefix}.{name}", "an array of at least one gain")


@controllers.register(params=JointPDParams)
class JointPD(Controller):
    """See the module docstring."""

    name = "joint_pd"
    needs_driven_coordinates = True

    @staticmethod
    def check_contract(params: JointPDParams, contract, section: str = "controller") -> None:
        """Every gain array has 1 value or one per tracked coordinate."""
        n = len(contract.coordinates)
        for name in ("kp", "kd", "ki"):
            g = getattr(params, name)
            if len(g) not in (1, n):
                raise ConfigError(f"{section}.{name}", f"1 or {n} gains (one per tracked coordinate: "
                                  + ", ".join(c.name for c in contract.coordinates) + ")", got=list(g), has_got=True)

    def __init__(self, params: JointPDParams, constants, period: float, resolutions=None, input_delay: float = 0.0,
                 *, contract):
        self.check_contract(params, contract)
        self.T = period
        self.coords = contract.coordinates
        n = len(self.coords)
        self.gains = {name: (g * n if len(g) == 1 else g) for name in ("kp", "kd", "ki")
                      for g in (getattr(params, name),)}
        self.command_units = contract.command_units
        self.reset()

    def reset(self):
        self.integral = [0.0] * len(self.coords)

    def step(self, t, y, r, estimate):
        """Each tracked joint's command ``kp e + kd de/dt + ki int(e)`` from its measured ``y`` against the reference
        ``r`` (Hutchinson & Vidyasagar eq. 8.11); an observer's ``estimate`` is not used."""
        u = {name: 0.0 for name in self.command_units}
        kp, kd, ki = self.gains["kp"], self.gains["kd"], self.gains["ki"]
        for i, c in enumerate(self.coords):
            qd, vd, _ad = c.keys
            e = r[qd] - y[c.position]
            u[c.command] += kp[i] * e + kd[i] * (r[vd] - y[c.velocity]) + ki[i] * self.integral[i]
            self.integral[i] += self.T * e
        return u
