"""Classical friction: static + kinetic (Coulomb) + viscous, asymmetric.

Leonard & Krishnaprasad (P4) eq. (1): ``F = Fk*sgn(V) + mu*V`` while moving and
``F = Fs*sgn(F_applied)`` (up to) at rest; eqs. (6) and (9) let every
coefficient differ between the positive and the negative direction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import ConfigError
from ..params import param
from ..registry import laws
from .base import StaticFrictionLaw

__all__ = ["Classical"]

_SRC = "P4 eqs. (1), (6), (9)"


@laws.register
@dataclass(frozen=True)
class Classical(StaticFrictionLaw):
    """Static + kinetic + viscous friction with asymmetric coefficients (P4 eqs. 1, 6, 9).

    Sliding: ``F = Fk+ + b+*v`` for ``v > 0`` and ``F = -Fk- + b-*v`` for
    ``v < 0``; at rest the joint sticks while the applied force lies in
    ``[-Fs-, Fs+]`` (true stick, see :class:`~.base.StaticFrictionLaw`).
    Magnitudes of the negative-direction levels are given as positive numbers.
    """

    name: ClassVar[str] = "classical"
    summary: ClassVar[str] = "static + kinetic + viscous, asymmetric"
    source: ClassVar[str] = "P4 eqs. 1, 6, 9"
    # (low, high) pairs validate() wants ordered, low <= high (a fit searches the high one as an excess)
    ordered: ClassVar[tuple[tuple[str, str], ...]] = (("fk_pos", "fs_pos"), ("fk_neg", "fs_neg"))
    fs_pos: float = param(
        1.0, unit="N or N·m", source=_SRC, doc="static (breakaway) level, positive direction", min=0.0,
        search=(0.0, 0.5)
    )
    fs_neg: float = param(1.0, unit="N or N·m", source=_SRC, doc="static level magnitude, negative direction", min=0.0,
                          search=(0.0, 0.5))
    fk_pos: float = param(0.5, unit="N or N·m", source=_SRC, doc="kinetic (Coulomb) level, positive direction", min=0.0,
                          search=(0.0, 0.3))
    fk_neg: float = param(0.5, unit="N or N·m", source=_SRC, doc="kinetic level magnitude, negative direction", min=0.0,
                          search=(0.0, 0.3))
    viscous_pos: float = param(
        0.0, unit="N·s/m or N·m·s/rad", source=_SRC, doc="viscous coefficient (P4's mu), v > 0", min=0.0,
        search=(0.0, 1.0)
    )
    viscous_neg: float = param(0.0, unit="N·s/m or N·m·s/rad", source=_SRC, doc="viscous coefficient, v < 0", min=0.0,
                               search=(0.0, 1.0))

    def validate(self, prefix: str) -> None:
        """Refuse a kinetic level above its direction's static level (``prefix``: the table's key)."""
        if self.fk_pos > self.fs_pos:
            raise ConfigError(
                f"{prefix}.fk_pos", f"a kinetic level <= fs_pos = {self.fs_pos:g}", got=self.fk_pos, has_got=True
            )
        if self.fk_neg > self.fs_neg:
            raise ConfigError(
                f"{prefix}.fk_neg", f"a kinetic level <= fs_neg = {self.fs_neg:g}", got=self.fk_neg, has_got=True
            )

    def slip_force(self, v, s):
        """Kinetic plus viscous friction of the direction ``s``: ``fk_pos + viscous_pos v`` (s > 0) or ``-fk_neg +
        viscous_neg v`` (P4 eqs. 1, 6, 9)."""
        if s > 0:
            return self.fk_pos + self.viscous_pos * v
        return -self.fk_neg + self.viscous_neg * v

    def breakaway(self, s):
        """The static level of the direction ``s``: ``fs_pos`` or ``fs_neg`` (P4 eq. 1)."""
        return self.fs_pos if s > 0 else self.fs_neg
