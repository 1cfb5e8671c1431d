"""Friction observers, one per module; built from the scenario's ``[observer]`` table."""

from __future__ import annotations

from ..errors import ConfigError
from ..params import build
from .base import Observer
from .friedland_park import FriedlandPark, FriedlandParkParams

__all__ = ["Observer", "FriedlandPark", "FriedlandParkParams", "OBSERVERS", "make_observer"]

OBSERVERS = {"none": None, "friedland_park": (FriedlandPark, FriedlandParkParams)}


def make_observer(table, plant, period: float, prefix: str = "observer") -> Observer | None:
    """Build the observer named by ``table['type']`` (``None`` for ``"none"``)."""
    table = dict(table or {"type": "none"})
    kind = table.get("type", "none")
    if kind not in OBSERVERS:
        raise ConfigError(f"{prefix}.type", "one of " + ", ".join(repr(k) for k in OBSERVERS), got=kind, has_got=True)
    if kind == "none":
        if len(table) > 1:
            extra = next(k for k in table if k != "type")
            raise ConfigError(f"{prefix}.{extra}", "no other key for observer type 'none'")
        return None
    cls, params_cls = OBSERVERS[kind]
    return cls(build(params_cls, table, prefix, ignore=("type",)), plant.constants(), period)
