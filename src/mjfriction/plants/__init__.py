"""Plants: one module per testbed, each beside its MJCF in ``models/``."""

from .base import Plant, Signal
from .dcmotor import DCMotor, DCMotorParams
from .wagon import Wagon, WagonParams

__all__ = ["Plant", "Signal", "Wagon", "WagonParams", "DCMotor", "DCMotorParams", "PLANTS"]

PLANTS: dict[str, type[Plant]] = {"wagon": Wagon, "dcmotor": DCMotor}
"""Plant classes by model name (the scenario's ``model`` key)."""
