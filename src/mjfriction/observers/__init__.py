"""Friction observers, one per module; the registry maps the scenario's ``observer.type``."""

from __future__ import annotations

from .base import Observer
from .friedland_park import FriedlandPark, FriedlandParkParams

__all__ = ["Observer", "FriedlandPark", "FriedlandParkParams", "OBSERVERS", "build_observer"]

OBSERVERS = {"none": (None, None), "friedland_park": (FriedlandPark, FriedlandParkParams)}
"""``type`` -> (observer class, parameter dataclass)."""


def build_observer(kind: str, params, plant, period: float) -> Observer | None:
    """Instantiate observer ``kind`` (``None`` for ``"none"``)."""
    if kind == "none":
        return None
    return OBSERVERS[kind][0](params, plant.constants(), period)
