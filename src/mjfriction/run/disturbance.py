"""An impulsive force on one body (the scenario's ``[disturbance]``), and the state limits of a run (``[limits]``).

The disturbance is a constant force ``F = impulse/duration * direction/|direction|`` at the body's
centre of mass (``xfrc_applied``) from ``start`` for ``duration`` seconds, both whole multiples of the
control period: the loop sets and clears it between two periods, so the physics between samples
stays one ``mj_step(m, d, n)`` call (P2 Figs. 6-7: a disturbance of the upper link).

Limits map a true signal to the largest magnitude it may reach: beyond it the run stops as
*diverged* (its log kept), e.g. a pendulum that has fallen over.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ConfigError, DivergenceError
from ..params import param, whole_multiple

__all__ = ["DisturbanceParams", "Disturbance", "check_limits", "build_limits"]


@dataclass(frozen=True)
class DisturbanceParams:
    """The ``[disturbance]`` table."""

    body: str = param("", unit="", source="scenario", doc="body the force acts on (at its centre of mass)")
    start: float = param(1.0, unit="s", source="scenario", doc="when the force starts (a multiple of the period)",
                         min=0.0)
    duration: float = param(0.008, unit="s", source="assumed: one P2 control period (8 ms), an impulse to the loop",
                            doc="how long it acts (a multiple of the control period)", min=0.0, exclusive_min=True)
    impulse: float = param(0.0, unit="N·s", source="scenario", doc="impulse of the force (force x duration)")
    direction: tuple[float, ...] = param((1.0, 0.0, 0.0), unit="-", source="scenario (world frame)",
                                         doc="direction of the force")

    def validate(self, prefix: str) -> None:
        """Refuse a disturbance without a body or with a zero direction (``prefix``: the table's key in messages)."""
        if not self.body:
            raise ConfigError(f"{prefix}.body", "the name of a body of the model")
        if len(self.direction) != 3 or not any(self.direction):
            raise ConfigError(f"{prefix}.direction", "3 numbers, not all zero", got=list(self.direction), has_got=True)


class Disturbance:
    """A :class:`DisturbanceParams` bound to a compiled plant."""

    def __init__(self, params: DisturbanceParams, plant, period: float, prefix: str = "disturbance"):
        self.params = params
        bid = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, params.body)
        if bid < 1:
            names = [mujoco.mj_id2name(plant.model, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(1, plant.model.nbody)]
            raise ConfigError(f"{prefix}.body", "a body of the model: " + ", ".join(n for n in names if n),
                              got=params.body, has_got=True)
        self.body = bid
        k0 = whole_multiple(params.start, period, f"{prefix}.start", "control_period") if params.start > 0 else 0
        n = whole_multiple(params.duration, period, f"{prefix}.duration", "control_period")
        self.periods = range(k0, k0 + n)  # control periods during which the force acts
        u = np.asarray(params.direction, float)
        self.force = params.impulse / params.duration * u / np.linalg.norm(u)
        self._data = plant.data

    def apply(self, k: int) -> None:
        """Set the force for control period ``k`` (cleared outside the window)."""
        self._data.xfrc_applied[self.body, :3] = self.force if k in self.periods else 0.0


def build_limits(table: Mapping, signals: Mapping[str, str], prefix: str = "limits") -> dict[str, float]:
    """``signal -> bound`` from the ``[limits]`` table (positive numbers, known signals)."""
    out = {}
    for name, value in (table or {}).items():
        if name not in signals:
            raise ConfigError(f"{prefix}.{name}", "a signal of the plant: " + ", ".join(signals))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 or not math.isfinite(value):
            raise ConfigError(f"{prefix}.{name}", f"a positive number ({signals[name]})", got=value, has_got=True)
        out[name] = float(value)
    return out


def check_limits(t: float, true: Mapping[str, float], limits: Mapping[str, float], units: Mapping[str, str]) -> None:
    """Raise :class:`DivergenceError` if a signal is beyond its bound."""
    for name, bound in limits.items():
        v = true[name]
        if not abs(v) <= bound:
            raise DivergenceError(t, f"|{name}| = {abs(v):.4g} {units.get(name, '')} beyond limits.{name} = "
                                     f"{bound:g} (the run is lost)")
