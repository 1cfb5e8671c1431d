"""Controllers, one per module; built from the scenario's ``[controller]`` table."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError
from ..params import build
from .base import Controller, OpenLoop
from .wagon_pid import WagonPID, WagonPIDParams

__all__ = ["Controller", "OpenLoop", "WagonPID", "WagonPIDParams", "CONTROLLERS", "make_controller"]

CONTROLLERS = {"none": None, "wagon_pid": (WagonPID, WagonPIDParams)}


def make_controller(table, plant, period: float, prefix: str = "controller") -> Controller:
    """Build the controller named by ``table['type']`` for ``plant``."""
    table = dict(table or {"type": "none"})
    kind = table.get("type", "none")
    if kind not in CONTROLLERS:
        raise ConfigError(f"{prefix}.type", "one of " + ", ".join(repr(k) for k in CONTROLLERS), got=kind, has_got=True)
    if kind == "none":
        build(_Empty, table, prefix, ignore=("type",))
        return OpenLoop({k: s.unit for k, s in plant.commands.items()})
    cls, params_cls = CONTROLLERS[kind]
    return cls(build(params_cls, table, prefix, ignore=("type",)), plant.constants(), period)


@dataclass(frozen=True)
class _Empty:
    """No parameters."""
