"""P0's servo (Fig. 2): two linear controllers C1 = A1/B1, C2 = A2/B2 around a mass, plus the friction compensation.

The force is ``F = C1 (r - C2 y) + F_hat`` (``F_hat`` the compensator's estimate, already scaled by its gain
g), designed so that with perfect compensation the closed loop is
``H(s) = wn^2/(s^2 + 2 zeta wn s + wn^2)`` (P0 eq. 4):

* **design 1** (``design = "pd"``, P0 section 3.1): ``A1 = m wn^2``, ``A2 = (2 zeta/wn) s + 1``,
  ``B1 = B2 = 1``: ``F = m wn^2 (r - y) - 2 zeta m wn y_dot``; ``m y'' = F`` then gives ``H(s)``;
* **design 2** (``design = "prefilter"``, P0 section 3.2, eqs. 8-11, the OCR's algebra rebuilt):
  ``A1 = k s``, ``B1 = s^2 + 2 zeta wn s + wn^2``, ``A2 = b (s^2 + 2 zeta wn s + wn^2)``, ``B2 = 1``, so
  ``F = k s r/B1(s) - k b s y = k b d/dt (H(s) r - y)``: a prefilter ``H(s)`` on the reference and a
  derivative action of gain ``k b`` on the filtered error. With ``m s^2 y = F``:
  ``y/r = k/((m s + k b) B1(s)) = [k b/(m s + k b)] H(s)``, whose DC gain is ``1/(b wn^2)``: unit DC
  gain fixes ``b = 1/wn^2`` (then ``k > 0`` makes the extra pole ``-k b/m`` stable), and the closed
  loop tends to ``H(s)`` as ``k`` grows (P0 eq. 10). The linear part the friction block sees (force
  from velocity) is the constant ``G = k b = k/wn^2`` (P0 eq. 11).

The prefilter runs in the loop as its exact ZOH discretisation at the control period (python-control
``c2d``); the velocity is the measured one (P0's servo measures it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import param
from ..registry import controllers
from .base import Controller

__all__ = ["KarnoppServoParams", "KarnoppServo"]

_P0 = "P0 section 4"


@dataclass(frozen=True)
class KarnoppServoParams:
    """P0's servo design (defaults: design 1 with the desired H(s) of P0 section 4)."""

    design: str = param("pd", unit="", choices=("pd", "prefilter"), source="P0 sections 3.1 and 3.2",
                        doc="'pd': design 1; 'prefilter': design 2")
    wn: float = param(2.0, unit="rad/s", source=f"{_P0} (inferred: the OCR keeps '2')", doc="natural frequency of H(s)",
                      min=0.0, exclusive_min=True)
    zeta: float = param(0.5, unit="-", source=f"{_P0} (inferred: the OCR keeps '5')", doc="damping ratio of H(s)",
                        min=0.0, exclusive_min=True)
    k: float = param(150.0, unit="N·s/m·(rad/s)^2 (k b = k/wn^2 in N·s/m)",
                     source="P0 section 4 (k = 150 with exact compensation)",
                     doc="design 2's gain k (its derivative gain is k/wn^2)", min=0.0, exclusive_min=True)


@controllers.register(params=KarnoppServoParams)
class KarnoppServo(Controller):
    """See the module docstring."""

    name = "servo"
    needs_constants = ("m",)
    needs_signals = ("x", "v")
    needs_commands = ("F",)
    needs_coordinates = ("x",)
    command_units = {"F": "N"}

    def __init__(self, params: KarnoppServoParams, constants, period: float, resolutions=None, input_delay: float = 0.0,
                 *, contract):
        import control

        self.p, self.T, self.m = params, period, float(constants.m)
        wn, z = params.wn, params.zeta
        self.b = 1.0 / wn ** 2
        # prefilter H(s) in controllable form: state (r_f, r_f_dot), input r
        A = np.array([[0.0, 1.0], [-wn * wn, -2 * z * wn]])
        B = np.array([[0.0], [wn * wn]])
        sysd = control.c2d(control.ss(A, B, np.eye(2), 0.0), period, method="zoh")
        self.Ad, self.Bd = np.asarray(sysd.A), np.asarray(sysd.B).reshape(-1)
        self.reset()

    def report(self):
        out = {"design": self.p.design, "wn": self.p.wn, "zeta": self.p.zeta}
        if self.p.design == "prefilter":
            out.update(k=self.p.k, b=self.b, derivative_gain=self.p.k * self.b)
        else:
            out.update(kp=self.m * self.p.wn ** 2, kd=2 * self.p.zeta * self.m * self.p.wn)
        return out

    def reset(self) -> None:
        self.xf = None

    def step(self, t, y, r, estimate):
        """P0's servo force at ``t``: design 1's PD or design 2's prefilter and derivative loop (P0 eqs. 4, 8-11) on the
        measured ``y`` and reference ``r``, plus the compensator's ``estimate``."""
        p = self.p
        ref = r.get("x_d", 0.0)
        if p.design == "pd":  # design 1: F = C1 (r - C2 y) = m wn^2 (r - y - (2 zeta/wn) y_dot)
            f = self.m * p.wn ** 2 * (ref - y["x"] - 2 * p.zeta / p.wn * y["v"])
        else:  # design 2: F = k b (d/dt H(s) r - y_dot)
            if self.xf is None:
                self.xf = np.array([y["x"], 0.0])  # the prefilter starts at rest where the mass is
            f = p.k * self.b * (self.xf[1] - y["v"])
            self.xf = self.Ad @ self.xf + self.Bd * ref
        if estimate is not None and "F_hat" in estimate:
            f += estimate["F_hat"]
        return {"F": f}
