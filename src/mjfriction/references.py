"""Reference trajectories (desired position, velocity, acceleration)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar



from .errors import ConfigError
from .params import build, param

__all__ = ["Reference", "Ramp", "Hold", "Sine", "Step", "make_reference", "REFERENCES"]


@dataclass(frozen=True)
class Reference:
    """Base: :meth:`__call__` returns ``{"x_d", "v_d", "a_d"}`` at time ``t``."""

    name: ClassVar[str] = ""

    def __call__(self, t: float) -> dict[str, float]:
        raise NotImplementedError


@dataclass(frozen=True)
class Ramp(Reference):
    """``x_d(t) = offset + slope*t`` (P1 section IV: ramp at 0.05 m/s)."""

    name: ClassVar[str] = "ramp"
    slope: float = param(0.05, unit="m/s", source="P1 section IV", doc="ramp velocity")
    offset: float = param(0.0, unit="m", source="P1 section IV (starts at the wagon's rest position)", doc="value at t = 0")

    def __call__(self, t):
        return {"x_d": self.offset + self.slope * t, "v_d": self.slope, "a_d": 0.0}


@dataclass(frozen=True)
class Hold(Reference):
    """Constant set-point (default reference of open-loop runs)."""

    name: ClassVar[str] = "hold"
    value: float = param(0.0, unit="m", source="scenario", doc="set-point")

    def __call__(self, t):
        return {"x_d": self.value, "v_d": 0.0, "a_d": 0.0}


@dataclass(frozen=True)
class Sine(Reference):
    """``x_d(t) = offset + A*sin(2*pi*f*t)`` (P4 eq. 28: A = 0.25 rad, f = 0.1 ... 1 Hz)."""

    name: ClassVar[str] = "sine"
    amplitude: float = param(0.25, unit="m or rad", source="P4 eq. (28), section 4 (A = 0.25 rad)", doc="amplitude A")
    frequency: float = param(0.5, unit="Hz", source="P4 Table 1 (1, 0.5, 0.25, 0.1 Hz)", doc="frequency f", min=0.0,
                             exclusive_min=True)
    offset: float = param(0.0, unit="m or rad", source="P4 section 4 (initial position, Table 2)", doc="centre of the motion")

    def __call__(self, t):
        w = 2.0 * math.pi * self.frequency
        s, c = math.sin(w * t), math.cos(w * t)
        return {"x_d": self.offset + self.amplitude * s, "v_d": self.amplitude * w * c,
                "a_d": -self.amplitude * w * w * s}


@dataclass(frozen=True)
class Step(Reference):
    """``x_d = offset`` before ``time``, ``offset + amplitude`` from then on (P4 section 4: 0.25 rad step)."""

    name: ClassVar[str] = "step"
    amplitude: float = param(0.25, unit="m or rad", source="P4 section 4 (0.25 rad step)", doc="step height")
    time: float = param(0.0, unit="s", source="scenario", doc="time of the step", min=0.0)
    offset: float = param(0.0, unit="m or rad", source="scenario", doc="value before the step")

    def __call__(self, t):
        return {"x_d": self.offset + (self.amplitude if t >= self.time else 0.0), "v_d": 0.0, "a_d": 0.0}


REFERENCES = {c.name: c for c in (Ramp, Hold, Sine, Step)}


def make_reference(table, prefix: str = "reference") -> Reference:
    table = dict(table or {"type": "hold"})
    kind = table.get("type", "hold")
    if kind not in REFERENCES:
        raise ConfigError(f"{prefix}.type", "one of " + ", ".join(repr(k) for k in REFERENCES), got=kind, has_got=True)
    return build(REFERENCES[kind], table, prefix, ignore=("type",))


