"""The Karnopp friction compensator of P0 (eq. 3), scaled by a gain g.

.. math:: F_{comp} = g \\cdot \\begin{cases} \\hat F_c \\,\\mathrm{sgn}(\\dot y) & |\\dot y| > dv \\\\
                                           \\hat F_s \\,\\mathrm{sgn}(F_e) & |\\dot y| \\le dv \\end{cases}

``F_e`` is the applied force; P0 takes the controller's force command for it ("to avoid precise
measuring of Fe"; the compensation then "increases Fe in the correct direction", ``|Fe + Fs sgn(Fe)| > Fs``):
here the controller's own output of the last period, the command minus the compensation it carried (with
the total command the compensator would hold a stuck mass in place with its own push).
The estimate ``F_hat = F_comp`` (N) is added to the force by the controller. Over- and
under-compensation are compensator levels above or below the plant's true ones.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..friction.base import sgn
from ..params import param
from ..registry import observers
from .base import Observer

__all__ = ["KarnoppCompensatorParams", "KarnoppCompensator"]

_SRC = "P0 eq. (3)"



@dataclass(frozen=True)
class KarnoppCompensatorParams:
    """The compensator's levels and gain (defaults: P0's exact compensation, g = 1)."""

    fc: float = param(6.0, unit="N", source=f"{_SRC}, P0 section 4 (Fc = 6 N)", doc="Coulomb level Fc_hat", min=0.0)
    fs: float = param(25.0, unit="N", source=f"{_SRC}, P0 section 4 (Fs = 25 N)", doc="static level Fs_hat", min=0.0)
    dv: float = param(0.02, unit="m/s", source=f"{_SRC}, P0 section 4 (dv = 0.02 m/s)", doc="stick band dv",
                      min=0.0, exclusive_min=True)
    g: float = param(1.0, unit="-", source="P0 Fig. 2 (design 1: tuned; design 2: 1)", doc="compensator gain g",
                     min=0.0)


@observers.register(params=KarnoppCompensatorParams)
class KarnoppCompensator(Observer):
    """See the module docstring."""

    name = "karnopp_compensator"
    estimate_units = {"F_hat": "N"}
    needs_signals = ("v",)

    def __init__(self, params: KarnoppCompensatorParams, constants, period: float):
        self.p = params
        self.reset()

    def reset(self) -> None:
        self._fe = 0.0
        self._f = 0.0

    def update(self, t, y, r, u_prev):
        """P0 eq. 3 from the measured velocity in ``y``, times ``g``: ``fc sgn(v)`` outside the band ``|v| > dv``,
        inside it ``fs`` in the direction of the controller's last force without the compensation."""
        v = y["v"]
        p = self.p
        f = p.fc * sgn(v) if abs(v) > p.dv else p.fs * sgn(self._fe)
        self._f = p.g * f
        return {"F_hat": self._f}

    def applied(self, u) -> None:
        """Keep the controller's force ``u`` less the compensation last added: the direction the band's ``fs`` takes
        next."""
        self._fe = float(next(iter(u.values()))) - self._f  # the controller's force, without the compensation
