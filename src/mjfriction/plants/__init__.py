"""Plants: one module per testbed, each beside its MJCF in ``models/``."""

from .base import Plant, Signal
from .wagon import Wagon, WagonParams

__all__ = ["Plant", "Signal", "Wagon", "WagonParams", "PLANTS"]

PLANTS: dict[str, type[Plant]] = {"wagon": Wagon}
"""Plant classes by model name (the scenario's ``model`` key)."""
