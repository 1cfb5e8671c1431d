"""LuGre friction (Canudas de Wit, Olsson, Åström & Lischinsky 1995)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ConfigError
from ..params import param
from ..registry import laws
from .base import FrictionLaw, exp_relax, sgn

__all__ = ["LuGre"]

_SRC = "Canudas de Wit et al. 1995, eqs. (2)-(4)"


@laws.register
@dataclass(frozen=True)
class LuGre(FrictionLaw):
    """``dz/dt = v - sigma0*|v|*z/g(v)``, ``F = sigma0*z + sigma1*dz/dt + sigma2*v``.

    ``g(v) = Fc + (Fs - Fc)*exp(-(v/vs)^2)`` (Canudas de Wit et al. 1995,
    eqs. 2-4).  Steady state: ``F = g(v)*sgn(v) + sigma2*v``; pre-sliding
    stiffness ``dF/dx = sigma0`` at ``z = 0``.

    Notes
    -----
    Discretisation: ``z`` is integrated exactly with ``v`` frozen over the step
    (it relaxes to ``g(v)*sgn(v)/sigma0`` at rate ``sigma0*|v|/g(v)``), and the
    damping term uses the step's mean bristle rate ``(z(h) - z(0))/h``, so the
    force stays bounded where an explicit Euler step of the stiff bristle
    blows up at breakaway.
    """

    name: ClassVar[str] = "lugre"
    summary: ClassVar[str] = "LuGre"
    source: ClassVar[str] = "Canudas de Wit et al. 1995"
    # (low, high) pairs validate() wants ordered, low <= high (a fit searches the high one as an excess)
    ordered: ClassVar[tuple[tuple[str, str], ...]] = (("fc", "fs"),)
    n_state: ClassVar[int] = 1
    state_names: ClassVar[tuple[str, ...]] = ("z",)
    state_units: ClassVar[tuple[str, ...]] = ("m or rad",)
    sigma0: float = param(1e5, unit="N/m or N·m/rad", source=_SRC + " (value of their example)",
                          doc="bristle stiffness", min=0.0, exclusive_min=True, search=(10.0, 2000.0))
    sigma1: float = param(
        316.0, unit="N·s/m or N·m·s/rad", source=_SRC + " (sqrt(sigma0) for 1 kg)", doc="bristle damping", min=0.0,
        search=(0.0, 20.0)
    )
    sigma2: float = param(
        0.4, unit="N·s/m or N·m·s/rad", source=_SRC + " (value of their example)", doc="viscous coefficient", min=0.0,
        search=(0.0, 1.0)
    )
    fc: float = param(1.0, unit="N or N·m", source=_SRC + " (value of their example)", doc="Coulomb level", min=0.0,
                      exclusive_min=True, search=(0.0, 0.3))
    fs: float = param(
        1.5, unit="N or N·m", source=_SRC + " (value of their example)", doc="static level", min=0.0,
        exclusive_min=True, search=(0.0, 0.5)
    )
    vs: float = param(1e-3, unit="m/s or rad/s", source=_SRC + " (value of their example)", doc="Stribeck velocity",
                      min=0.0, exclusive_min=True, search=(0.01, 3.0))

    def validate(self, prefix: str) -> None:
        """Refuse a Coulomb level above the static one (``prefix``: the table's key)."""
        if self.fc > self.fs:
            raise ConfigError(f"{prefix}.fc", f"a Coulomb level <= fs = {self.fs:g}", got=self.fc, has_got=True)

    def g(self, v: float) -> float:
        """Stribeck curve ``g(v)`` (N)."""
        return self.fc + (self.fs - self.fc) * math.exp(-((v / self.vs) ** 2))

    def initial_state(self):
        return (0.0,)

    def step(self, v, state, ctx, h):
        """``sigma0 z + sigma1 dz/dt + sigma2 v`` and the bristle state after ``h``: ``dz/dt = v - sigma0 |v| z /
        g(v)`` solved exactly with ``v`` held, the damping on the step's mean bristle rate (Canudas de Wit et al.
        1995, eqs. 2-4)."""
        z = float(state[0])
        if v == 0.0:
            return self.sigma0 * z, (z,)
        g = self.g(v)
        z_new = exp_relax(z, g * sgn(v) / self.sigma0, self.sigma0 * abs(v) / g, h)
        return self.sigma0 * z + self.sigma1 * (z_new - z) / h + self.sigma2 * v, (z_new,)

    def steady(self, v):
        """The friction at constant velocity ``v`` (array): ``g(v) sgn(v) + sigma2 v``, the law's steady state."""
        v = np.asarray(v, dtype=float)
        return (self.fc + (self.fs - self.fc) * np.exp(-((v / self.vs) ** 2))) * np.sign(v) + self.sigma2 * v
