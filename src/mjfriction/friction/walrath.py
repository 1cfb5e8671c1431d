"""Walrath's first-order friction model (Leonard & Krishnaprasad, P4 eqs. 12-13)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ConfigError
from ..params import param
from ..registry import laws
from .base import FrictionLaw, exp_relax, sgn

__all__ = ["Walrath"]


@laws.register
@dataclass(frozen=True)
class Walrath(FrictionLaw):
    """``tau*dTf/dt + Tf = Tc*sgn(thd)`` (P4 eq. 12).

    The time constant is either Walrath's ``tau = Tc/(sigma*|thd|)`` (P4
    eq. 13; set ``sigma``), which makes the law Dahl's with exponent 1, or a
    fixed ``omega = 1/tau`` (set ``omega``), the form P4's AEC III schedules on
    the RMS velocity.  Exactly one of the two must be positive.

    Notes
    -----
    Each step is the exact solution of eq. (12) with ``thd`` frozen over the
    step; the force of the step is the state at its start.
    """

    name: ClassVar[str] = "walrath"
    summary: ClassVar[str] = "first order, sigma- or fixed-omega form"
    source: ClassVar[str] = "P4 eqs. 12-13"
    n_state: ClassVar[int] = 1
    state_names: ClassVar[tuple[str, ...]] = ("Tf",)
    state_units: ClassVar[tuple[str, ...]] = ("N·m or N",)
    # the pair of which exactly one must be positive (validate(); the engine plugin reads it too)
    one_positive: ClassVar[tuple[str, str]] = ("sigma", "omega")
    tc: float = param(
        0.0813, unit="N·m or N", source="P4 section 5 (Fk = 0.72 lbf·in)", doc="Coulomb level Tc", min=0.0
    )
    sigma: float = param(0.0, unit="N·m/rad or N/m", source="P4 eq. (13)", doc="rest stiffness (0: use omega)", min=0.0)
    omega: float = param(
        3.5, unit="1/s", source="P4 Fig. 5b (omega_opt at 0.3 rad/s RMS)", doc="fixed 1/tau (0: use sigma)", min=0.0
    )

    def validate(self, prefix: str) -> None:
        """Refuse both or neither of ``sigma`` and ``omega`` positive (``prefix``: the table's key)."""
        if (self.sigma > 0.0) == (self.omega > 0.0):
            raise ConfigError(f"{prefix}.sigma", "exactly one of sigma and omega to be positive",
                              got=(self.sigma, self.omega), has_got=True)

    def rate(self, v: float) -> float:
        """``1/tau`` for velocity ``v`` (1/s)."""
        if self.omega > 0.0:
            return self.omega
        return self.sigma * abs(v) / self.tc if self.tc > 0.0 else 0.0

    def initial_state(self):
        return (0.0,)

    def step(self, v, state, ctx, h):
        """The force ``Tf`` now and its state after ``h``: the exact solution of ``tau dTf/dt + Tf = Tc sgn(v)`` over
        the step, ``1/tau`` from :meth:`rate` (P4 eqs. 12-13)."""
        tf = float(state[0])
        return tf, (exp_relax(tf, self.tc * sgn(v), self.rate(v), h),)

    def steady(self, v):
        """The friction at constant velocity ``v`` (array): ``Tc sgn(v)`` (P4 eq. 12's fixed point)."""
        return self.tc * np.sign(np.asarray(v, dtype=float))
