"""Modified first-order Dahl model of Fang, Chen & Cheang 2001 (P2 eqs. 7-9)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..params import param
from ..registry import laws
from .base import FrictionLaw, exp_relax, sgn

__all__ = ["ModifiedDahl"]


@laws.register
@dataclass(frozen=True)
class ModifiedDahl(FrictionLaw):
    """``eps*dz/dt = -|v|*z + |v|*f(v)``, ``F = z + alpha2*v`` (P2 eqs. 7-8).

    ``f(v) = (alpha0 + alpha1*exp(-(v/v0)^2))*sgn(v)``: ``alpha0`` Coulomb level,
    ``alpha0 + alpha1`` breakaway, ``v0`` Stribeck velocity, ``alpha2`` viscous.

    Notes
    -----
    ``discretisation = "exact"`` (default) integrates eq. (7) exactly with the
    velocity frozen over the step, which is stable at any speed.
    ``discretisation = "paper"`` is P2 eq. (9),
    ``z(k+1) = (1 - T|v|/eps)*z(k) + (T/eps)*|v|*f(v)``, which diverges once
    ``T|v|/eps > 2``; as in P2, above ``T|v|/eps > switch_ratio`` the state is
    replaced by the steady state ``alpha0*sgn(v)``.  (P2's digest prints
    ``f(v)`` without the ``|v|`` factor in eq. 7; eq. 9 shows it.)
    """

    name: ClassVar[str] = "modified_dahl"
    summary: ClassVar[str] = "modified first-order Dahl (exact or the paper's eq. 9)"
    source: ClassVar[str] = "P2 eqs. 7-9"
    n_state: ClassVar[int] = 1
    state_names: ClassVar[tuple[str, ...]] = ("z",)
    state_units: ClassVar[tuple[str, ...]] = ("N",)
    alpha0: float = param(
        1.5, unit="N", source="P2 section 4 (60 % of the identified value)", doc="Coulomb level", min=0.0
    )
    alpha1: float = param(
        1.5, unit="N", source="P2 section 4", doc="breakaway excess (static = alpha0 + alpha1)", min=0.0
    )
    alpha2: float = param(
        0.0, unit="N·s/m", source="assumed: P2's value is not legible", doc="viscous coefficient", min=0.0
    )
    eps: float = param(
        1e-3, unit="m", source="P2 section 4", doc="pre-sliding length epsilon", min=0.0, exclusive_min=True
    )
    v0: float = param(0.04, unit="m/s", source="P2 section 4", doc="Stribeck velocity", min=0.0, exclusive_min=True)
    discretisation: str = param(
        "exact", unit="", source="P2 eq. (9) for 'paper'", doc="state update", choices=("exact", "paper")
    )
    switch_ratio: float = param(1.0, unit="-",
                                source="assumed: P2 names a threshold without value; 1 keeps eq. (9) monotone",
                                doc="T|v|/eps above which 'paper' switches to the steady state", min=0.0,
                                exclusive_min=True)

    def f(self, v: float) -> float:
        """Steady-state level ``f(v)`` of P2 eq. (8)."""
        return (self.alpha0 + self.alpha1 * math.exp(-((v / self.v0) ** 2))) * sgn(v)

    def initial_state(self):
        return (0.0,)

    def step(self, v, state, ctx, h):
        """``z + alpha2 v`` and ``z`` after ``h``: ``eps dz/dt = -|v| z + |v| f(v)`` solved exactly, or P2's recursion
        eq. 9 (``discretisation``; P2 eqs. 7-9)."""
        z = float(state[0])
        force = z + self.alpha2 * v
        if self.discretisation == "exact":
            z_new = exp_relax(z, self.f(v), abs(v) / self.eps, h)
        else:
            r = h * abs(v) / self.eps
            z_new = self.alpha0 * sgn(v) if r > self.switch_ratio else (1.0 - r) * z + r * self.f(v)
        return force, (z_new,)

    def steady(self, v):
        """The friction at constant velocity ``v`` (array): ``f(v) sgn(v) + alpha2 v`` with ``f(v) = alpha0 + alpha1
        exp(-(v/v0)^2)`` (P2 eq. 8)."""
        v = np.asarray(v, dtype=float)
        return (self.alpha0 + self.alpha1 * np.exp(-((v / self.v0) ** 2))) * np.sign(v) + self.alpha2 * v
