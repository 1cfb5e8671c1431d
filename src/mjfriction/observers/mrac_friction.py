"""AEC I: MRAC after Gilbert & Winston with asymmetric kinetic friction (P4 section 3, eq. 6).

P4 gives the structure, not the equations: a model-reference adaptive
friction compensator (Gilbert & Winston's satellite-telescope design),
modified for position tracking with computed torque plus integration, with
the asymmetric kinetic model of eq. (6),

    Tf_hat = a1*(sgn(thd) + 1)/2 + a2*(sgn(thd) - 1)/2,

and "filters to reduce the order of the system". Reconstruction used here:
the reference model is the nominal closed loop of the computed-torque
controller, so its model-following error is the tracking error ``e``; the
Lyapunov-type law adapts ``a1, a2`` (both >= 0, magnitudes) with the filtered
error ``e_f = LPF(ė + lam*e)`` (first-order filter of time constant
``filter_tau``):

    da_i/dt = gamma * phi_i * e_f,   phi = ((s+1)/2, (s-1)/2).

P4 reports the best results only after 400 s; the gain is set to make the
adaptation that slow (docs/p4-motor.md), which is what distinguishes AEC I from AEC II.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["MracFrictionParams", "MracFriction"]


@dataclass(frozen=True)
class MracFrictionParams:
    """Adaptation of AEC I."""

    gamma: float = param(0.05, unit="N·m/rad per s", min=0.0,
                         source="chosen: time constant of the estimate of the order of P4's 400 s",
                         doc="adaptation gain")
    lam: float = param(10.0, unit="1/s", min=0.0, source="chosen: as AEC II's psi", doc="error weight in ė + lam*e")
    filter_tau: float = param(0.1, unit="s", min=0.0, exclusive_min=True,
                              source="assumed: filter 'to reduce the order' (P4), 5 samples at 50 Hz",
                              doc="time constant of the error filter")
    bound: float = param(3.0, unit="-", min=0.0, exclusive_min=True, source="assumed: as AEC II",
                         doc="a_i <= bound x design_fk")
    design_fk: float = param(0.0813, unit="N·m", min=0.0, exclusive_min=True,
                             source="P4 section 4: kinetic friction 0.72 lbf·in", doc="scale of the bound")


@observers.register(params=MracFrictionParams)
class MracFriction(Observer):
    """See the module docstring."""

    name = "aec1"
    estimate_units = {"F_hat": "N·m", "fk_hat": "N·m", "a1": "N·m", "a2": "N·m"}
    needs_signals = ("x", "v")
    needs_coordinates = ("x",)

    def __init__(self, params: MracFrictionParams, constants, period: float):
        self.p = params
        self.T = period
        self.decay = float(np.exp(-period / params.filter_tau))
        self.reset()

    def reset(self):
        self.a = np.zeros(2)
        self.ef = 0.0

    def update(self, t, y, r, u_prev):
        """One period of AEC I (P4 eq. 6, Gilbert & Winston's MRAC): the two kinetic levels driven by the filtered error
        of the measured ``y`` against ``r``, clipped; returns ``F_hat`` and the levels."""
        p = self.p
        e = r["x_d"] - y["x"]
        self.ef = self.decay * self.ef + (1 - self.decay) * ((r["v_d"] - y["v"]) + p.lam * e)
        s = float(np.sign(y["v"]))
        phi = np.array([(s + 1) / 2, (s - 1) / 2])
        self.a = np.clip(self.a + self.T * p.gamma * phi * self.ef, 0.0, p.bound * p.design_fk)
        f = float(phi @ self.a)
        return {"F_hat": f, "fk_hat": float(self.a.mean()), "a1": float(self.a[0]), "a2": float(self.a[1])}
