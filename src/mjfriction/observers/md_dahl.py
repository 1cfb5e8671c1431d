"""P2's friction compensator: the modified first-order Dahl model run on the estimated cart velocity.

Fang, Chen & Cheang 2001 (P2) eqs. (7)-(9): the compensator's internal friction state follows

.. math:: z(k+1) = \\left(1 - \\frac{T|v(k)|}{\\epsilon}\\right) z(k) + \\frac{T}{\\epsilon}|v(k)|\\,f(v(k)),
          \\qquad \\hat F(k) = z(k) + \\alpha_2 v(k)

with ``f(v) = (alpha0 + alpha1*exp(-(v/v0)^2))*sgn(v)`` (the law
:class:`~mjfriction.friction.ModifiedDahl`, ``discretisation = "paper"``, is the one formula of both
the model and this compensator), ``T`` the control period and ``v(k)`` the cart velocity by a direct
difference of the prefiltered measured position (no velocity sensor, P2 III.D;
:mod:`mjfriction.design.differencing`).

**The switch.** Eq. (9) is a first-order recursion with pole ``1 - T|v|/eps``; it diverges once
``|1 - T|v|/eps| > 1``, i.e. above ``v* = 2 eps/T`` (0.25 m/s at P2's ``eps = 1 mm``, ``T = 8 ms``;
P2 V reports the controller's overflow at "high" cart speeds). Above ``switch_ratio*eps/T``
(``switch_ratio = 2``: exactly ``v*``) the state is replaced by its steady value
``alpha0*sgn(v(k-1))``, as P2 prescribes. ``F_hat`` (N) is added to the command by the controller
(:class:`~mjfriction.controllers.StateFeedback`, P2 eq. 6).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..design.differencing import PrefilteredDifference
from ..friction import ModifiedDahl
from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["MdDahlParams", "MdDahl", "divergence_velocity"]

_SRC = "P2 section V (tuned values)"


@dataclass(frozen=True)
class MdDahlParams:
    """P2's compensator tuning (section V)."""

    alpha0: float = param(1.5, unit="N", source=f"{_SRC}: 60 % of the identified Coulomb level, against "
                          "over-compensation", doc="Coulomb level alpha0", min=0.0)
    alpha1: float = param(1.5, unit="N", source=f"{_SRC}: set above the identified value (low velocity resolution)",
                          doc="breakaway excess alpha1", min=0.0)
    alpha2: float = param(0.0, unit="N·s/m", source="assumed: P2 gives no compensator value; the viscous friction is "
                          "in the LQR design model", doc="viscous term alpha2", min=0.0)
    eps: float = param(1e-3, unit="m", source=_SRC, doc="time-constant length epsilon", min=0.0, exclusive_min=True)
    v0: float = param(0.04, unit="m/s", source=_SRC, doc="Stribeck velocity v0", min=0.0, exclusive_min=True)
    switch_ratio: float = param(2.0, unit="-", min=0.0, exclusive_min=True,
                                source="derived: eq. (9) diverges for T|v|/eps > 2 (module docstring)",
                                doc="T|v|/eps above which F_hat is the steady value alpha0*sgn(v)")
    prefilter_hz: float = param(20.0, unit="Hz", min=0.0,
                                source="assumed: as controller.prefilter_hz (the controller's velocity estimate)",
                                doc="cut-off of the position prefilter of the velocity estimate (0: none)")


def divergence_velocity(eps: float, period: float) -> float:
    """``v* = 2 eps/T``: above it the recursion of P2 eq. (9) diverges (module docstring)."""
    return 2.0 * eps / period


@observers.register(params=MdDahlParams)
class MdDahl(Observer):
    """See the module docstring."""

    name = "md_dahl"
    estimate_units = {"F_hat": "N", "v_hat": "m/s", "switched": "-"}
    needs_signals = ("x",)

    def __init__(self, params: MdDahlParams, constants, period: float):
        self.p, self.T = params, period
        self.law = ModifiedDahl(alpha0=params.alpha0, alpha1=params.alpha1, alpha2=params.alpha2, eps=params.eps,
                                v0=params.v0, discretisation="paper", switch_ratio=params.switch_ratio)
        self.v_switch = params.switch_ratio * params.eps / period
        self.diff = PrefilteredDifference(1, period, params.prefilter_hz)
        self.reset()

    def reset(self) -> None:
        self.z = self.law.initial_state()
        self.diff.reset()

    def update(self, t, y, r, u_prev):
        """One period of the modified-Dahl compensator (P2 eqs. 7-9) on the velocity estimated from the measured ``y``;
        returns ``F_hat``."""
        _xf, (v,) = self.diff.update([y["x"]])
        force, self.z = self.law.step(v, self.z, None, self.T)  # F_hat(k) = z(k) + alpha2 v(k); z(k+1) by eq. 9
        return {"F_hat": force, "v_hat": v, "switched": float(abs(v) > self.v_switch)}
