"""Karnopp stick-slip friction (P0; Karnopp 1985)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ConfigError
from ..params import param
from ..registry import laws
from .base import FREE, HELD, FrictionLaw, sgn

__all__ = ["Karnopp"]

_SRC = "P0 (Karnopp model), section 2"


@laws.register
@dataclass(frozen=True)
class Karnopp(FrictionLaw):
    """Karnopp model with stick band ``dv`` (P0, section 2).

    * ``|v| < dv`` (stick band): ``F = F_app`` if ``|F_app| <= Fs``, else
      ``F = Fs*sgn(F_app)`` (breakaway);
    * ``|v| >= dv`` (slip): ``F = Fc*sgn(v) + b*v``.

    Notes
    -----
    In the band Karnopp's model cancels the net force, which only holds the
    velocity *constant*.  With ``deadbeat = true`` (default) the band force is
    the dead-beat force of :class:`~.base.StickContext` (:func:`~.stick.solve_stick`), which also
    cancels the residual velocity in one step (true stick, no creep).  With
    ``deadbeat = false`` the original form is used.  The law has no internal
    state (the band is decided from the velocity alone); as a predictor
    (no stick context) it returns the sliding branch outside the band and zero
    inside.
    """

    name: ClassVar[str] = "karnopp"
    summary: ClassVar[str] = "Karnopp with stick band"
    source: ClassVar[str] = "P0"
    # (low, high) pairs validate() wants ordered, low <= high (a fit searches the high one as an excess)
    ordered: ClassVar[tuple[tuple[str, str], ...]] = (("fc", "fs"),)
    fc: float = param(6.0, unit="N or N·m", source=_SRC, doc="Coulomb level Fc", min=0.0, search=(0.0, 0.3))
    fs: float = param(25.0, unit="N or N·m", source=_SRC, doc="maximum static level Fs", min=0.0, search=(0.0, 0.5))
    dv: float = param(
        0.02, unit="m/s or rad/s", source=_SRC, doc="half-width of the stick band", min=0.0, exclusive_min=True,
        search=(0.001, 0.1)
    )
    viscous: float = param(
        0.0, unit="N·s/m or N·m·s/rad", source="assumed: P0 has none; 0 disables", doc="viscous coefficient b", min=0.0,
        search=(0.0, 1.0)
    )
    deadbeat: bool = param(
        True, unit="", source="departure from P0, see Notes", doc="cancel the residual velocity in the band"
    )

    def validate(self, prefix: str) -> None:
        """Refuse a Coulomb level above the static one (``prefix``: the table's key)."""
        if self.fc > self.fs:
            raise ConfigError(f"{prefix}.fc", f"a Coulomb level <= fs = {self.fs:g}", got=self.fc, has_got=True)

    def role(self, v, state):
        """``HELD`` inside the stick band ``|v| < dv`` with the dead-beat band force, else ``FREE`` (P0 section 2)."""
        return HELD if (self.deadbeat and abs(v) < self.dv) else FREE

    def hold_limit(self, s):
        """The static level ``fs``: the most the band holds (P0 section 2)."""
        return self.fs

    def breakaway_force(self, s):
        """``s fs``, no state (Karnopp 1985: breaking away from the band at the static level)."""
        return s * self.fs, ()

    def step(self, v, state, ctx, h):
        """Outside the band ``fc sgn(v) + viscous v``; inside it the force that cancels the rest of the applied force,
        saturated at ``fs`` (P0 section 2), or the stick solve's dead-beat band force (``deadbeat``)."""
        if abs(v) >= self.dv:
            return self.fc * sgn(v) + self.viscous * v, ()
        if ctx is None:
            return 0.0, ()
        if self.deadbeat:  # the band force of the stick solve (for one joint: the saturated dead-beat force)
            from .stick import solve_stick
            f, _ = solve_stick([self], [v], [()], [ctx.a_free], [[ctx.minv]], h)
            return f[0], ()
        f = ctx.a_free / ctx.minv
        return math.copysign(min(abs(f), self.fs), f), ()

    def steady(self, v):
        """The friction at constant velocity ``v`` (array): ``fc sgn(v) + viscous v`` outside the band, 0 inside."""
        v = np.asarray(v, dtype=float)
        return np.where(np.abs(v) >= self.dv, self.fc * np.sign(v) + self.viscous * v, 0.0)
