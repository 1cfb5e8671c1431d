"""Reference trajectories (desired position, velocity, acceleration)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar



from .errors import ConfigError
from .params import build, param

__all__ = ["Reference", "Ramp", "Hold", "make_reference", "REFERENCES"]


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


REFERENCES = {c.name: c for c in (Ramp, Hold)}


def make_reference(table, prefix: str = "reference") -> Reference:
    table = dict(table or {"type": "hold"})
    kind = table.get("type", "hold")
    if kind not in REFERENCES:
        raise ConfigError(f"{prefix}.type", "one of " + ", ".join(repr(k) for k in REFERENCES), got=kind, has_got=True)
    return build(REFERENCES[kind], table, prefix, ignore=("type",))


