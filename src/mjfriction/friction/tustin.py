"""Tustin friction as used by Merzouki et al. 2002 (P1 eqs. 17-18), reconstructed."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..errors import ConfigError
from ..params import param
from ..registry import laws
from .base import StaticFrictionLaw

__all__ = ["Tustin"]


@laws.register
@dataclass(frozen=True)
class Tustin(StaticFrictionLaw):
    """``F = max(mu + (alpha0 - mu)*exp(-|v|/x_stri) - alpha2*|v|, 0)*sgn(v)`` (P1 eqs. 11, 15, 17-18).

    Notes
    -----
    The OCR of P1 eqs. (17)-(18) is garbled: the law is scaled by a contact
    pressure ``P0`` and the wagon length ``a`` (``pi*P0*a^2``), which the text
    takes as known.  We reconstruct the standard Tustin law (Tustin 1947, as
    in Armstrong-Hélouvry's survey): an exponential Stribeck decay from the
    static level ``alpha0`` to the dynamic level ``mu`` with characteristic
    velocity ``x_stri``; the scale factors are absorbed into ``alpha0`` and
    ``mu``.  ``alpha2`` (N·s/m) is the slope of P1's velocity-*weakening*
    branch: eq. (11) writes the sliding friction as ``Fd - alpha2*|xd|`` and
    eq. (15) the relative damping as ``q = (c - alpha2)/(2*sqrt(k*m))``, so with
    P1's ``c = 1 < alpha2 = 12`` steady sliding is unstable, which is what
    produces the stairs of P1 Fig. 5.  The magnitude is clamped at zero
    (friction never drives), i.e. the law is meant for ``|v| < mu/alpha2``
    (0.33 m/s with the defaults); P1's symbol-less "17 N" could not be placed
    in this law consistently and is not used.  The dynamic level
    ``mu`` is the unknown the P1 observer estimates (it is linear in the law:
    ``F = mu*sigma(v) + F_known(v)``, see :meth:`split`).  At rest the joint
    sticks up to ``alpha0`` (true stick, :class:`~.base.StaticFrictionLaw`).
    """

    name: ClassVar[str] = "tustin"
    summary: ClassVar[str] = "Tustin (reconstructed, see below)"
    source: ClassVar[str] = "P1 eqs. 11, 15, 17-18"
    # (low, high): the dynamic level below the static one (P1's stick-slip premise; validate() and the plugin)
    ordered: ClassVar[tuple[tuple[str, str], ...]] = (("mu", "alpha0"),)
    alpha0: float = param(8.0, unit="N", source="P1 section IV", doc="static friction level", min=0.0)
    mu: float = param(4.0, unit="N",
                      source="assumed: P1 gives no legible value; alpha0/2 keeps alpha0 > mu, the paper's stick-slip "
                             "premise", doc="dynamic (Coulomb) level, the observer's unknown", min=0.0)
    alpha2: float = param(12.0, unit="N·s/m", source="P1 section IV, eqs. (11), (15)",
                          doc="slope of the velocity-weakening branch", min=0.0)
    x_stri: float = param(
        5e-3, unit="m/s", source="P1 section IV", doc="Stribeck velocity", min=0.0, exclusive_min=True
    )

    def validate(self, prefix: str) -> None:
        """Refuse a dynamic level ``mu`` above the static ``alpha0`` (``prefix``: the table's key)."""
        if self.mu > self.alpha0:
            raise ConfigError(f"{prefix}.mu", f"a dynamic level <= alpha0 = {self.alpha0:g} (the static level: a law "
                              "whose friction rises as the joint breaks away has no stick-slip)", got=self.mu,
                              has_got=True)

    def sigma(self, v: float) -> float:
        """Regressor of ``mu``: ``(1 - exp(-|v|/x_stri))*sgn(v)``."""
        return (1.0 - math.exp(-abs(v) / self.x_stri)) * ((v > 0) - (v < 0))

    def known(self, v: float) -> float:
        """The part of the (unclamped) law that does not depend on ``mu``."""
        return (self.alpha0 * math.exp(-abs(v) / self.x_stri) - self.alpha2 * abs(v)) * ((v > 0) - (v < 0))

    def split(self, v: float) -> tuple[float, float]:
        """``(sigma(v), F_known(v))`` with ``F = mu*sigma(v) + F_known(v)`` (unclamped branch)."""
        return self.sigma(v), self.known(v)

    def slip_force(self, v, s):
        """``max(mu + (alpha0 - mu) exp(-|v|/x_stri) - alpha2 |v|, 0) s`` (P1 eqs. 11, 15, 17-18)."""
        e = math.exp(-abs(v) / self.x_stri)
        return max(self.mu + (self.alpha0 - self.mu) * e - self.alpha2 * abs(v), 0.0) * s

    def breakaway(self, s):
        """The static level ``alpha0`` (the law at v = 0)."""
        return self.alpha0
