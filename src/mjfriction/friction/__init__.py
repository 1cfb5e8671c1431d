"""Friction laws, one per module, and the registry that builds them from a scenario.

=================  ==========================================  ======================
``law =``          class                                       source
=================  ==========================================  ======================
``classical``      :class:`~.classical.Classical`              P4 eqs. (1), (6), (9)
``stribeck``       :class:`~.stribeck.Stribeck`                P4 eq. (4)
``karnopp``        :class:`~.karnopp.Karnopp`                  P0, Karnopp 1985
``tustin``         :class:`~.tustin.Tustin`                    P1 eqs. (17)-(18)
``dahl``           :class:`~.dahl.Dahl`                        P4 eqs. (2)-(3)
``walrath``        :class:`~.walrath.Walrath`                  P4 eqs. (12)-(13)
``modified_dahl``  :class:`~.modified_dahl.ModifiedDahl`       P2 eqs. (7)-(9)
``lugre``          :class:`~.lugre.LuGre`                      Canudas de Wit 1995
=================  ==========================================  ======================
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ConfigError
from ..params import build
from .base import SLIP, STICK, FrictionLaw, StaticFrictionLaw, StickContext
from .classical import Classical
from .dahl import Dahl
from .karnopp import Karnopp
from .lugre import LuGre
from .modified_dahl import ModifiedDahl
from .stribeck import Stribeck
from .tustin import Tustin
from .walrath import Walrath

__all__ = ["FrictionLaw", "StaticFrictionLaw", "StickContext", "STICK", "SLIP", "LAWS", "make_law",
           "Classical", "Stribeck", "Karnopp", "Tustin", "Dahl", "Walrath", "ModifiedDahl", "LuGre"]

LAWS: dict[str, type[FrictionLaw]] = {c.name: c for c in
                                      (Classical, Stribeck, Karnopp, Tustin, Dahl, Walrath, ModifiedDahl, LuGre)}


def make_law(table: Mapping[str, Any], prefix: str = "friction") -> FrictionLaw:
    """Build a law from a table with a ``law`` key and the law's parameters."""
    name = table.get("law")
    if name not in LAWS:
        raise ConfigError(f"{prefix}.law", "one of " + ", ".join(repr(n) for n in LAWS), got=name, has_got="law" in table)
    return build(LAWS[name], table, prefix, ignore=("law",))
