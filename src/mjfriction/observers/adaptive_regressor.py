"""AEC II: Craig's adaptive computed torque with friction regressors (P4 section 3, eqs. 7-11).

The controller (:mod:`..controllers.computed_torque`) adds ``(c2/c3)*F_hat``;
with ``F_hat = phi(thd)^T p_hat`` the error obeys

    ë + kd*ė + kp*e + ki*int(e) = c2*(Tf - phi^T p_hat)

and Craig's law adapts along the regressor with a filtered error
(P4 after Craig 1988): ``dp_hat/dt = gamma * phi * e1``, integrated at the
control period. Craig's computed torque has no integral and filters
``e1 = ė + psi*e``; P4 adds integration to the loop, and its KYP-lemma proof
needs the map from the friction mismatch ``c2*(Tf - F_hat)`` to ``e1`` to be
strictly positive real. With the integral ``H(s) = (s^2 + psi*s) / (s^3 + kd s^2
+ kp s + ki)`` is not (its real part is negative at low frequency, and a
constant mismatch gives e1 = 0 once the integrator has absorbed it), so here

    e1 = ė + psi*e + psi_integral*int(e)

and with ``psi = kp/kd``, ``psi_integral = ki/kd`` (the PID feedback over kd)
``H(s) = (kd s^2 + kp s + ki) / (kd (s^3 + kd s^2 + kp s + ki))``, positive
real when ``kp < kd^2`` and ``kp^2 > 2 ki kd`` (true of the benchmark gains);
the sampled, delayed loop keeps it positive up to ~10 Hz. The estimate
then converges to the least-squares fit of the regressor to the true friction
along the motion (metric ``fk_fit_window``). The parameters are kept in a box
(P4 reports drift of this law and suggests resetting or bounding it).

Regressors (``model``), in torque units, ``s = sgn(thd)`` of the measured velocity:

* ``a`` (eq. 8): ``[thd, s]``, p = (extra viscous, kinetic)
* ``b`` (eq. 9): ``[thd(1+s)/2, thd(1-s)/2, (s+1)/2, (s-1)/2]``, asymmetric
* ``c`` (eq. 10): ``[thd, s, thd^2 s]``, Taylor-linearised Stribeck
* ``d`` (eq. 11): ``[thd, s, |thd|^0.5 s]``, Stribeck after Canudas de Wit

``fk_hat`` is the kinetic estimate (``p2``; for ``b`` the mean of ``p3, p4``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["AdaptiveRegressorParams", "AdaptiveRegressor", "regressor"]


@dataclass(frozen=True)
class AdaptiveRegressorParams:
    """Adaptation of AEC II (gains chosen in docs/p4-motor.md)."""

    model: str = param("a", unit="", source="P4 eqs. (8)-(11); Table 1 uses model (a)", choices=("a", "b", "c", "d"),
                       doc="friction regressor")
    gamma: float = param(5.0, unit="N·m/rad", min=0.0,
                         source="chosen (README): of 1, 2, 3, 5, 7, 10 the one with the best worst-case "
                                "reduction over the four P4 frequencies at 50 Hz (11, 23, 28, 33, 0, -16 % "
                                "with psi_integral 49.5, all at 0.1 Hz, on the plant before the ripple and delay were "
                                "calibrated); above it a ~9 Hz oscillation of the then delayed 50 Hz loop grew",
                         doc="adaptation gain of the Coulomb-like terms")
    gamma_viscous: float = param(
        0.0,
        unit="N·m·s/rad^2",
        min=0.0,
        source="chosen (README): 0, the viscous part is the nominal c1 of the computed torque; "
        "adapted too (0.5), it trades against the kinetic term: at 1 Hz and 50 Hz "
        "the kinetic estimate runs to 0.18 N·m and AEC II gains 0 % over PID",
        doc="adaptation gain of the velocity-weighted terms",
    )
    psi: float = param(18.13, unit="1/s", min=0.0,
                       source="chosen (README): kp/kd of the P4 50 Hz benchmark gains, so e1 = (PID feedback)/kd "
                              "and the map from friction mismatch to e1 is positive real up to ~10 Hz",
                       doc="proportional weight of the filtered error e1 = ė + psi*e + psi_integral*int(e)")
    psi_integral: float = param(66.68, unit="1/s^2", min=0.0,
                                source="chosen (README): ki/kd of the P4 50 Hz benchmark gains (see psi); "
                                       "0 (Craig's e1 = ė + psi*e) leaves a negative real part below 0.4 Hz "
                                       "with the integral action, which biased the estimate low",
                                doc="integral weight of the filtered error")
    bound: float = param(3.0, unit="-", min=0.0, exclusive_min=True,
                         source="assumed: |p| <= bound x the nominal kinetic friction (anti-drift box)",
                         doc="parameter box, in units of design_fk (and design_fk per rad/s for velocity terms)")
    design_fk: float = param(0.0813, unit="N·m", min=0.0, exclusive_min=True,
                             source="P4 section 4: kinetic friction 0.72 lbf·in", doc="scale of the parameter box")


def regressor(model: str, v: float) -> np.ndarray:
    """Friction regressor of P4 eqs. (8)-(11) at velocity ``v`` (rad/s)."""
    s = float(np.sign(v))
    if model == "a":
        return np.array([v, s])
    if model == "b":
        return np.array([v * (1 + s) / 2, v * (1 - s) / 2, (s + 1) / 2, (s - 1) / 2])
    if model == "c":
        return np.array([v, s, v * v * s])
    return np.array([v, s, math.sqrt(abs(v)) * s])


_VELOCITY_TERMS = {"a": (True, False), "b": (True, True, False, False), "c": (True, False, True),
                   "d": (True, False, False)}


@observers.register(params=AdaptiveRegressorParams)
class AdaptiveRegressor(Observer):
    """See the module docstring."""

    name = "aec2"
    needs_signals = ("x", "v")
    needs_coordinates = ("x",)

    def __init__(self, params: AdaptiveRegressorParams, constants, period: float):
        self.p = params
        self.T = period
        vel = np.array(_VELOCITY_TERMS[params.model])
        self.gain = np.where(vel, params.gamma_viscous, params.gamma)
        self.hi = np.full(len(vel), params.bound * params.design_fk)
        self.lo = np.where(vel, -self.hi, 0.0)  # Coulomb-like terms are dissipative: >= 0
        n = len(vel)
        self.estimate_units = {"F_hat": "N·m", "fk_hat": "N·m", **{f"p{i + 1}": "N·m or N·m·s/rad" for i in range(n)}}
        self.reset()

    def reset(self):
        self.theta = np.zeros(len(self.gain))
        self.integral = 0.0

    def _out(self, v: float) -> dict[str, float]:
        f = float(regressor(self.p.model, v) @ self.theta)
        fk = 0.5 * (self.theta[2] + self.theta[3]) if self.p.model == "b" else self.theta[1]
        return {"F_hat": f, "fk_hat": float(fk), **{f"p{i + 1}": float(x) for i, x in enumerate(self.theta)}}

    def update(self, t, y, r, u_prev):
        """One period of AEC II (P4 eqs. 7-11): the parameters along the regressor ``phi(v)`` driven by ``e1 = de/dt +
        psi e + psi_i int(e)`` of the measured ``y`` against ``r``, clipped to their bounds; returns the friction
        estimate."""
        e = r["x_d"] - y["x"]
        e1 = (r["v_d"] - y["v"]) + self.p.psi * e + self.p.psi_integral * self.integral
        self.integral += self.T * e
        phi = regressor(self.p.model, y["v"])
        self.theta = np.clip(self.theta + self.T * self.gain * phi * e1, self.lo, self.hi)
        return self._out(y["v"])
