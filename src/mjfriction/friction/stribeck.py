"""Stribeck friction (Leonard & Krishnaprasad, P4 eq. 4)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..errors import ConfigError
from ..params import param
from ..registry import laws
from .base import StaticFrictionLaw

__all__ = ["Stribeck"]

_SRC = "P4 eq. (4)"


@laws.register
@dataclass(frozen=True)
class Stribeck(StaticFrictionLaw):
    """``F = Fk*sgn(V) + mu*V + (Fs - Fk)*exp(-(|V|/Vstr)^delta)*sgn(V)`` (P4 eq. 4).

    P4 uses the Gaussian shape ``delta = 2``.  At rest the joint sticks up to
    ``Fs`` (true stick, see :class:`~.base.StaticFrictionLaw`); the sliding
    curve tends to ``Fs`` as ``V -> 0``, so breakaway is continuous.
    """

    name: ClassVar[str] = "stribeck"
    summary: ClassVar[str] = "Stribeck curve"
    source: ClassVar[str] = "P4 eq. 4"
    # (low, high) pairs validate() wants ordered, low <= high (a fit searches the high one as an excess)
    ordered: ClassVar[tuple[tuple[str, str], ...]] = (("fk", "fs"),)
    fs: float = param(1.0, unit="N or N·m", source=_SRC, doc="static (breakaway) level", min=0.0, search=(0.0, 0.5))
    fk: float = param(0.5, unit="N or N·m", source=_SRC, doc="kinetic (Coulomb) level", min=0.0, search=(0.0, 0.3))
    viscous: float = param(0.0, unit="N·s/m or N·m·s/rad", source=_SRC, doc="viscous coefficient (P4's mu)", min=0.0,
                           search=(0.0, 1.0))
    v_stribeck: float = param(
        0.01, unit="m/s or rad/s", source=_SRC, doc="Stribeck velocity Vstr", min=0.0, exclusive_min=True,
        search=(0.01, 3.0)
    )
    shape: float = param(
        2.0, unit="-", source="P4 eq. (4) (Gaussian)", doc="Stribeck exponent delta", min=0.0, exclusive_min=True,
        search=(0.5, 10.0)
    )

    def validate(self, prefix: str) -> None:
        """Refuse a kinetic level above the static one (``prefix``: the table's key)."""
        if self.fk > self.fs:
            raise ConfigError(f"{prefix}.fk", f"a kinetic level <= fs = {self.fs:g}", got=self.fk, has_got=True)

    def slip_force(self, v, s):
        """``(Fk + (Fs - Fk) exp(-(|v|/Vstr)^delta)) s + mu v`` (P4 eq. 4)."""
        drop = (self.fs - self.fk) * math.exp(-((abs(v) / self.v_stribeck) ** self.shape))
        return (self.fk + drop) * s + self.viscous * v

    def breakaway(self, s):
        """The static level ``Fs`` (P4 eq. 4 at v = 0)."""
        return self.fs
