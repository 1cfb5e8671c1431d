"""Controllers, one per module; the registry maps the scenario's ``controller.type``."""

from __future__ import annotations

from .base import Controller, OpenLoop
from .wagon_pid import WagonPID, WagonPIDParams

__all__ = ["Controller", "OpenLoop", "WagonPID", "WagonPIDParams", "CONTROLLERS", "build_controller"]

CONTROLLERS = {"none": (OpenLoop, None), "wagon_pid": (WagonPID, WagonPIDParams)}
"""``type`` -> (controller class, parameter dataclass)."""


def build_controller(kind: str, params, plant, period: float) -> Controller:
    """Instantiate controller ``kind`` with validated ``params`` for ``plant``."""
    if kind == "none":
        return OpenLoop({k: s.unit for k, s in plant.commands.items()})
    return CONTROLLERS[kind][0](params, plant.constants(), period)
