"""Extended, load-dependent Stribeck friction of servo gearboxes (Duclusaud & Passault, BAM models M1-M6).

Source: M. Duclusaud, G. Passault, "Extended Friction Models for the Physics Simulation of Servo
Actuators" (Rhoban, BAM), the friction *budget* of its models M1-M6 (read from its equations and its
``bam/model.py``; written again here). With ``v`` the joint velocity, ``tau_m`` the drive torque on the
joint (the motor, back-EMF included) and ``tau_e`` the external torque (gravity, passive and applied
forces), all seen by the law through its stick context (:class:`~.modes.StickContext`):

.. math::

    S(v) = \\exp(-|v / v_s|^{\\alpha})

    \\text{plain:}\\quad f(v) = f_b + k_l G + S(v)\\,(f_s + k_{ls} G), \\qquad G = |\\tau_e - \\tau_m|

    \\text{directional:}\\quad f(v) = f_b + G_d + S(v)\\,(f_s + G_s + Q), \\quad
    G_d = |k_e \\tau_e - k_m \\tau_m|, \\quad G_s = |k_{es} \\tau_e - k_{ms} \\tau_m|

    Q = [\\mathrm{sgn}\\,\\tau_e \\ne \\mathrm{sgn}\\,\\tau_m]\\,\\big([|\\tau_e| < |\\tau_m|]\\,q_e \\tau_e^2
        + [|\\tau_e| > |\\tau_m|]\\,q_m \\tau_m^2\\big)

and the friction is ``F = sgn(v) f(v) + f_v v`` while sliding; at rest the joint sticks while the force
that holds it is within ``f(0)`` (true stick, :class:`~.base.StaticFrictionLaw`) -- the budget BAM clips
its stopping torque to, ``f(v) + f_v |v|``. The models are presets of the parameters (zero: the term is
absent): M1 ``f_b, f_v``; M2 adds ``f_s, v_s, alpha``; M3 ``f_b, k_l, f_v``; M4 = M2 + M3 with ``k_ls``;
M5 directional with ``k_m, k_e, k_ms, k_es``; M6 = M5 with ``q_m, q_e`` (:data:`MODELS`). The quadratic
terms pair ``q_e`` with the case ``|tau_e| < |tau_m|`` as the source's code does.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

from ..params import param
from ..registry import laws
from .base import StaticFrictionLaw

__all__ = ["ExtendedFriction", "MODELS"]

_SRC = "Duclusaud & Passault, BAM (Rhoban/bam, bam/model.py)"
_T = "N·m"

MODELS = {
    "m1": ("friction_base", "friction_viscous"),
    "m2": ("friction_base", "friction_stribeck", "dtheta_stribeck", "alpha", "friction_viscous"),
    "m3": ("friction_base", "load_friction_base", "friction_viscous"),
    "m4": ("friction_base", "friction_stribeck", "load_friction_base", "load_friction_stribeck", "dtheta_stribeck",
           "alpha", "friction_viscous"),
    "m5": ("friction_base", "friction_stribeck", "load_friction_motor", "load_friction_external",
           "load_friction_motor_stribeck", "load_friction_external_stribeck", "dtheta_stribeck", "alpha",
           "friction_viscous"),
    "m6": ("friction_base", "friction_stribeck", "load_friction_motor", "load_friction_external",
           "load_friction_motor_stribeck", "load_friction_external_stribeck", "load_friction_motor_quad",
           "load_friction_external_quad", "dtheta_stribeck", "alpha", "friction_viscous"),
}
"""BAM's models M1-M6: the parameters each one has (the others are zero; M5 and M6 are ``directional``)."""


@laws.register
@dataclass(frozen=True)
class ExtendedFriction(StaticFrictionLaw):
    """Load-dependent Stribeck friction of a servo's gearbox (see the module docstring)."""

    name: ClassVar[str] = "extended"
    summary: ClassVar[str] = ("load-dependent Stribeck budget of a servo gearbox (BAM's M1-M6 as presets); sees the "
                              "drive and external torques")
    source: ClassVar[str] = "Duclusaud & Passault (BAM)"
    load_dependent: ClassVar[bool] = True
    friction_base: float = param(0.05, unit=_T, source=_SRC, doc="f_b: Coulomb level", min=0.0, search=(0.0, 0.2))
    friction_stribeck: float = param(0.0, unit=_T, source=_SRC, doc="f_s: Stribeck excess at rest", min=0.0,
                                     search=(0.0, 0.2))
    load_friction_base: float = param(0.0, unit="1", source=_SRC, doc="k_l: Coulomb level per N·m of |tau_e - tau_m|"
                                      " (plain form)", min=0.0, search=(0.0, 0.5))
    load_friction_stribeck: float = param(0.0, unit="1", source=_SRC, doc="k_ls: Stribeck excess per N·m of "
                                          "|tau_e - tau_m| (plain form)", min=0.0, search=(0.0, 1.0))
    load_friction_motor: float = param(0.0, unit="1", source=_SRC, doc="k_m: weight of the drive torque "
                                       "(directional form)", min=0.0, search=(0.0, 0.5))
    load_friction_external: float = param(0.0, unit="1", source=_SRC, doc="k_e: weight of the external torque "
                                          "(directional form)", min=0.0, search=(0.0, 0.5))
    load_friction_motor_stribeck: float = param(0.0, unit="1", source=_SRC, doc="k_ms: the drive's weight in the "
                                                "Stribeck excess (directional form)", min=0.0, search=(0.0, 1.0))
    load_friction_external_stribeck: float = param(0.0, unit="1", source=_SRC, doc="k_es: the external torque's "
                                                   "weight in the Stribeck excess (directional form)", min=0.0,
                                                   search=(0.0, 1.0))
    load_friction_motor_quad: float = param(0.0, unit="1/(N·m)", source=_SRC, doc="q_m: quadratic term of the "
                                            "drive torque (directional form)", min=0.0, search=(0.0, 0.01))
    load_friction_external_quad: float = param(0.0, unit="1/(N·m)", source=_SRC, doc="q_e: quadratic term of "
                                               "the external torque (directional form)", min=0.0, search=(0.0, 0.01))
    dtheta_stribeck: float = param(0.2, unit="rad/s", source=_SRC + "; any positive velocity (BAM's fit searches "
                                   "0.1-3, its published XL330 files hold 4.17 and 3.19)", doc="v_s: Stribeck velocity",
                                   min=0.0, exclusive_min=True, search=(0.01, 3.0))
    alpha: float = param(1.35, unit="1", source=_SRC + "; any positive exponent (BAM's fit searches 1-10, its "
                         "published STS3215 M4 holds 0.87)", doc="Stribeck exponent", min=0.0, exclusive_min=True,
                         search=(0.5, 10.0))
    friction_viscous: float = param(0.1, unit="N·m·s/rad", source=_SRC, doc="f_v: viscous coefficient", min=0.0,
                                    search=(0.0, 1.0))
    directional: bool = param(False, unit="-", source=_SRC, doc="the directional form (M5, M6) instead of the "
                              "plain one")
    tau_drive: ClassVar[float] = 0.0  # the loads of a step (N·m): set on the copy loaded() returns, not parameters
    tau_ext: ClassVar[float] = 0.0

    def loaded(self, tau_drive: float, tau_ext: float) -> ExtendedFriction:
        """This law at the loads of a step: ``tau_drive`` the drive torque, ``tau_ext`` the external one (N·m)."""
        return _replace_loads(self, tau_drive, tau_ext)

    def as_directional(self) -> ExtendedFriction:
        """The same friction in the directional form (M5, M6): ``k_m = k_e = k_l``, ``k_ms = k_es = k_ls``, since
        ``|k te - k tm| = k |te - tm|`` (equal up to rounding); a directional law is returned as it is. The point
        a fit of M5 or M6 starts from when it is given a plain model (M1-M4)."""
        if self.directional:
            return self
        return dataclasses.replace(
            self, directional=True, load_friction_base=0.0, load_friction_stribeck=0.0,
            load_friction_motor=self.load_friction_base, load_friction_external=self.load_friction_base,
            load_friction_motor_stribeck=self.load_friction_stribeck,
            load_friction_external_stribeck=self.load_friction_stribeck)

    def level(self, v: float) -> float:
        """The Coulomb-Stribeck level ``f(v)`` at the bound loads (the budget without its viscous part)."""
        tm, te = self.tau_drive, self.tau_ext
        stribeck = math.exp(-(abs(v / self.dtheta_stribeck) ** self.alpha))
        if self.directional:
            f = self.friction_base + abs(te * self.load_friction_external - tm * self.load_friction_motor)
            f += stribeck * self.friction_stribeck
            f += abs(te * self.load_friction_external_stribeck - tm * self.load_friction_motor_stribeck) * stribeck
            if _sign(te) != _sign(tm):
                quad = 0.0
                if abs(te) < abs(tm):
                    quad += self.load_friction_external_quad * abs(te) ** 2
                if abs(te) > abs(tm):
                    quad += self.load_friction_motor_quad * abs(tm) ** 2
                f += stribeck * quad
            return f
        g = abs(te - tm)
        f = self.friction_base + self.load_friction_base * g
        f += stribeck * self.friction_stribeck
        f += self.load_friction_stribeck * g * stribeck
        return f

    def slip_force(self, v, s):
        """``s level(v) + friction_viscous v``: the load-dependent Stribeck level of BAM's models M1-M6 plus viscous
        friction (Duclusaud & Passault)."""
        return s * self.level(v) + self.friction_viscous * v

    def breakaway(self, s):
        """The level at zero velocity, ``level(0)`` (BAM's static friction with its load terms)."""
        return self.level(0.0)


def _sign(x: float) -> float:
    return (x > 0.0) - (x < 0.0)


def _replace_loads(law: ExtendedFriction, tau_drive: float, tau_ext: float) -> ExtendedFriction:
    out = object.__new__(ExtendedFriction)  # no validation, no field copying beyond the dict: once per step
    out.__dict__.update(law.__dict__)
    out.__dict__["tau_drive"] = float(tau_drive)
    out.__dict__["tau_ext"] = float(tau_ext)
    return out
