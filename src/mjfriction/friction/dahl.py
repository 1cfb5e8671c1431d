"""Dahl friction with exponent i (Leonard & Krishnaprasad, P4 eqs. 2-3; Dahl 1968)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..params import param
from ..registry import laws
from .base import FrictionLaw, sgn

__all__ = ["Dahl", "dahl_relax"]

_SRC = "P4 eqs. (2)-(3)"


def dahl_relax(f: float, v: float, h: float, sigma: float, fc: float, i: float) -> float:
    """Exact Dahl state after ``h`` with the velocity ``v`` held constant.

    With ``u = 1 - (F/Fc)*sgn(v)`` eq. (2) becomes
    ``du/dt = -(sigma*|v|/Fc) * |u|^i * sgn(u)``, solved in closed form:
    ``|u| e^{-a h}`` for ``i = 1`` and ``(|u|^(1-i) - (1-i) a h)^(1/(1-i))``
    otherwise (clamped at 0 where it reaches zero in finite time, ``i < 1``).
    """
    s = sgn(v)
    if s == 0.0 or h <= 0.0:
        return f
    u = 1.0 - f * s / fc
    w = abs(u)
    a = sigma * abs(v) / fc
    if w == 0.0:
        w_new = 0.0
    elif i == 1.0:
        w_new = w * math.exp(-a * h)
    else:
        base = w ** (1.0 - i) - (1.0 - i) * a * h
        w_new = 0.0 if base <= 0.0 else base ** (1.0 / (1.0 - i))
    return s * fc * (1.0 - math.copysign(w_new, u))


@laws.register
@dataclass(frozen=True)
class Dahl(FrictionLaw):
    """Dahl's model: ``dF/dx = sigma*|1 - (F/Fc)*sgn(xd)|^i * sgn(1 - (F/Fc)*sgn(xd))`` (P4 eqs. 2-3).

    The friction force ``F`` itself is the internal state (an actuator
    activation in the plant).  Its rest stiffness (pre-sliding) is
    ``dF/dx = sigma`` at ``F = 0``; under steady sliding ``F -> Fc*sgn(v)``.

    Notes
    -----
    Discretisation: each step integrates eq. (2) exactly with the velocity
    frozen over the step (:func:`dahl_relax`), so the stiff state cannot
    overshoot ``Fc`` at any step size; the force of the step is the state at
    its start.
    """

    name: ClassVar[str] = "dahl"
    summary: ClassVar[str] = "Dahl with exponent i"
    source: ClassVar[str] = "P4 eqs. 2-3"
    n_state: ClassVar[int] = 1
    state_names: ClassVar[tuple[str, ...]] = ("F",)
    state_units: ClassVar[tuple[str, ...]] = ("N or N·m",)
    sigma: float = param(
        1.0e4, unit="N/m or N·m/rad", source=_SRC, doc="rest stiffness sigma", min=0.0, exclusive_min=True,
        search=(10.0, 2000.0)
    )
    fc: float = param(1.0, unit="N or N·m", source=_SRC, doc="Coulomb level Fc", min=0.0, exclusive_min=True,
                      search=(0.0, 0.3))
    exponent: float = param(
        1.5, unit="-", source="P4 section 2 (i about 1.5)", doc="Dahl exponent i", min=0.0, exclusive_min=True,
        search=(0.5, 3.0)
    )

    def initial_state(self):
        return (0.0,)

    def step(self, v, state, ctx, h):
        """The force ``F`` now and after ``h`` with ``v`` held: Dahl's ``dF/dx = sigma |1 - F sgn(v)/Fc|^i sgn(1 - F
        sgn(v)/Fc)`` solved exactly (P4 eqs. 2-3; Dahl 1968)."""
        f = float(state[0])
        return f, (dahl_relax(f, v, h, self.sigma, self.fc, self.exponent),)

    def steady(self, v):
        """The friction at constant velocity ``v`` (array): ``Fc sgn(v)`` (P4 eq. 3's fixed point)."""
        return self.fc * np.sign(np.asarray(v, dtype=float))
