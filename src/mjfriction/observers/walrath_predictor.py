"""AEC III: Walrath's first-order (Dahl) friction predictor, omega scheduled on RMS velocity (P4 eqs. 12-13).

P4 eq. (12): ``tau*dTf/dt + Tf = Tc*sgn(thd)``, a rewriting of Dahl's model
(eq. 3, i = 1) with ``tau = Tc/(sigma*|thd|)`` (eq. 13). P4 uses ``omega = 1/tau``
either fixed (the Fig. 5a series) or scheduled linearly on the RMS velocity
(Fig. 5b: ``omega = slope*thd_rms + intercept``). The prediction is the exact
solution of eq. (12) over one control period with ``sgn(thd)`` and ``omega``
held:

    Tf_hat <- Tc*s + (Tf_hat - Tc*s) * exp(-omega*T)

``thd_rms`` is the RMS of the measured velocity over the last ``window`` s.
``Tc`` is held constant (P4 section 4).
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["WalrathPredictorParams", "WalrathPredictor"]


@dataclass(frozen=True)
class WalrathPredictorParams:
    """Predictor of AEC III."""

    omega_mode: str = param("scheduled", unit="", source="P4 section 3 (Fig. 5a fixed, Fig. 5b scheduled)",
                            choices=("fixed", "scheduled"), doc="fixed omega, or omega from the RMS velocity")
    omega: float = param(3.5, unit="1/s", min=0.0, exclusive_min=True,
                         source="P4 Fig. 5a (omega_opt = 3.5 1/s at f = 0.25 Hz)", doc="omega when fixed")
    slope: float = param(10.12, unit="1/rad", min=0.0,
                         source="fit of this testbed's Fig. 5b (mjfriction sweep p4_fig5 on the calibrated plant of "
                                "scenarios/p4_pid.toml: sigma0 = 2.5, the fitted ripple, no delay; R² 0.963; "
                                "docs/p4-motor.md); 3.35 1/s at P4's 0.3 rad/s (P4: 3.5)",
                         doc="d omega / d thd_rms")
    intercept: float = param(0.314, unit="1/s", source="as slope", doc="omega at zero RMS velocity")
    omega_min: float = param(0.1, unit="1/s", min=0.0, exclusive_min=True, source="assumed: keeps tau finite",
                             doc="lower limit of the scheduled omega")
    window: float = param(4.0, unit="s", min=0.0, exclusive_min=True,
                          source="assumed: one period at the slowest Fig. 5b frequency (0.25 Hz)",
                          doc="window of the RMS velocity")
    tc: float = param(0.0813, unit="N·m", min=0.0, source="P4 section 4: kinetic friction 0.72 lbf·in",
                      doc="kinetic friction Tc of eq. (12)")


@observers.register(params=WalrathPredictorParams)
class WalrathPredictor(Observer):
    """See the module docstring."""

    name = "aec3"
    estimate_units = {"F_hat": "N·m", "omega": "1/s", "v_rms": "rad/s"}
    needs_signals = ("v",)

    def __init__(self, params: WalrathPredictorParams, constants, period: float):
        self.p = params
        self.T = period
        self.n_window = max(1, int(round(params.window / period)))
        self.reset()

    def reset(self):
        self.f = 0.0
        self.buf = collections.deque(maxlen=self.n_window)
        self.sumsq = 0.0

    def update(self, t, y, r, u_prev):
        """One period of AEC III (P4 eqs. 12-13): Walrath's predictor with ``omega`` scheduled on the RMS velocity of
        the measured ``y``; returns the friction prediction."""
        p = self.p
        v = y["v"]
        if len(self.buf) == self.buf.maxlen:
            self.sumsq -= self.buf[0] ** 2
        self.buf.append(v)
        self.sumsq += v * v
        v_rms = math.sqrt(max(self.sumsq, 0.0) / len(self.buf))
        omega = p.omega if p.omega_mode == "fixed" else max(p.omega_min, p.slope * v_rms + p.intercept)
        s = (v > 0) - (v < 0)
        target = p.tc * s
        self.f = target + (self.f - target) * math.exp(-omega * self.T)
        return {"F_hat": self.f, "omega": omega, "v_rms": v_rms}
