"""Reference trajectories (desired position, velocity, acceleration), one per tracked coordinate.

A :class:`Reference` is one scalar trajectory; :class:`References` holds one
per tracked coordinate of the plant (:class:`~mjfriction.plants.contract.Coordinate`)
and gives the loop the flat mapping ``{<position>_d, <velocity>_d,
<acceleration>_d}`` of every coordinate (``x_d``, ``v_d``, ``a_d`` for the
wagon and the motor).

Scenario form: ``[reference]`` with a ``type`` applies to every tracked
coordinate; ``[reference.<coordinate>]`` tables give each its own (a
coordinate without one holds 0).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

from ..errors import ConfigError, close_names
from ..params import build, param

__all__ = ["Reference", "References", "Ramp", "Hold", "Sine", "Step", "Move", "make_reference", "make_references",
           "REFERENCES"]


@dataclass(frozen=True)
class Reference:
    """Base: :meth:`__call__` returns ``(position, velocity, acceleration)`` at time ``t``."""

    name: ClassVar[str] = ""

    def __call__(self, t: float) -> tuple[float, float, float]:
        raise NotImplementedError


@dataclass(frozen=True)
class Ramp(Reference):
    """``x_d(t) = offset + slope*t`` (P1 section IV: ramp at 0.05 m/s)."""

    name: ClassVar[str] = "ramp"
    slope: float = param(0.05, unit="m/s", source="P1 section IV", doc="ramp velocity")
    offset: float = param(
        0.0, unit="m", source="P1 section IV (starts at the wagon's rest position)", doc="value at t = 0"
    )

    def __call__(self, t):
        return self.offset + self.slope * t, self.slope, 0.0


@dataclass(frozen=True)
class Hold(Reference):
    """Constant set-point (default reference of open-loop runs)."""

    name: ClassVar[str] = "hold"
    value: float = param(0.0, unit="m", source="scenario", doc="set-point")

    def __call__(self, t):
        return self.value, 0.0, 0.0


@dataclass(frozen=True)
class Sine(Reference):
    """``x_d(t) = offset + A*sin(2*pi*f*t)`` (P4 eq. 28: A = 0.25 rad, f = 0.1 ... 1 Hz)."""

    name: ClassVar[str] = "sine"
    amplitude: float = param(0.25, unit="m or rad", source="P4 eq. (28), section 4 (A = 0.25 rad)", doc="amplitude A")
    frequency: float = param(0.5, unit="Hz", source="P4 Table 1 (1, 0.5, 0.25, 0.1 Hz)", doc="frequency f", min=0.0,
                             exclusive_min=True)
    offset: float = param(
        0.0, unit="m or rad", source="P4 section 4 (initial position, Table 2)", doc="centre of the motion"
    )

    def __call__(self, t):
        w = 2.0 * math.pi * self.frequency
        s, c = math.sin(w * t), math.cos(w * t)
        return self.offset + self.amplitude * s, self.amplitude * w * c, -self.amplitude * w * w * s


@dataclass(frozen=True)
class Step(Reference):
    """``x_d = offset`` before ``time``, ``offset + amplitude`` from then on (P4 section 4: 0.25 rad step)."""

    name: ClassVar[str] = "step"
    amplitude: float = param(0.25, unit="m or rad", source="P4 section 4 (0.25 rad step)", doc="step height")
    time: float = param(0.0, unit="s", source="scenario", doc="time of the step", min=0.0)
    offset: float = param(0.0, unit="m or rad", source="scenario", doc="value before the step")

    def __call__(self, t):
        return self.offset + (self.amplitude if t >= self.time else 0.0), 0.0, 0.0


@dataclass(frozen=True)
class Move(Reference):
    """A smooth point-to-point move from ``start`` to ``target`` in ``duration`` from ``time``: the quintic
    ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (zero velocity and acceleration at both ends; Biagiotti &
    Melchiorri, *Trajectory Planning for Automatic Machines and Robots*, 2008, section 2.1.5), standing in
    for the third-order set-point profile of P3 section 4.3 ("ref-3")."""

    name: ClassVar[str] = "move"
    start: float = param(0.0, unit="m or rad", source="P3 section 4.3 (0 rad)", doc="position before the move")
    target: float = param(1.0, unit="m or rad", source="P3 section 4.3 (1 rad)", doc="position after the move")
    time: float = param(0.5, unit="s", source="scenario", doc="when the move starts", min=0.0)
    duration: float = param(1.0, unit="s", source="assumed: P3 gives no duration", doc="how long the move takes",
                            min=0.0, exclusive_min=True)

    def __call__(self, t):
        tau = min(max((t - self.time) / self.duration, 0.0), 1.0)
        h, T = self.target - self.start, self.duration
        if tau <= 0.0 or tau >= 1.0:
            return self.start + h * (tau >= 1.0), 0.0, 0.0
        s = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
        ds = 30.0 * tau ** 2 * (1.0 - tau) ** 2
        dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
        return self.start + h * s, h * ds / T, h * dds / (T * T)


REFERENCES = {c.name: c for c in (Ramp, Hold, Sine, Step, Move)}


def make_reference(table, prefix: str = "reference") -> Reference:
    """The reference a scenario's ``[reference]`` ``table`` describes (default: hold); a bad key is a ConfigError on
    ``prefix``."""
    table = dict(table or {"type": "hold"})
    kind = table.get("type", "hold")
    if kind not in REFERENCES:
        raise ConfigError(f"{prefix}.type", "one of " + ", ".join(repr(k) for k in REFERENCES)
                          + close_names(kind, REFERENCES), got=kind, has_got=True)
    return build(REFERENCES[kind], table, prefix, ignore=("type",))


@dataclass(frozen=True)
class References:
    """One :class:`Reference` per tracked coordinate; called, the flat mapping the loop and controllers read."""

    coordinates: tuple  # of plants.contract.Coordinate
    by_coordinate: tuple[Reference, ...]
    per_coordinate: bool = False  # given as [reference.<coordinate>] tables

    def __call__(self, t: float) -> dict[str, float]:
        out = {}
        for c, ref in zip(self.coordinates, self.by_coordinate, strict=True):
            pos, vel, acc = ref(t)
            kq, kv, ka = c.keys
            out[kq], out[kv], out[ka] = pos, vel, acc
        return out

    def resolved(self) -> dict:
        """The scenario form, in the shape it was given, with every default filled in."""
        tables = [
            {"type": r.name, **{f.name: getattr(r, f.name) for f in dataclasses.fields(r)}} for r in self.by_coordinate
        ]
        if self.per_coordinate:
            return {c.name: t for c, t in zip(self.coordinates, tables, strict=True)}
        return tables[0] if tables else {"type": "hold", "value": 0.0}


def make_references(table, coordinates, prefix: str = "reference") -> References:
    """The scenario's ``[reference]`` for the plant's tracked ``coordinates`` (see the module docstring)."""
    table = dict(table or {})
    names = [c.name for c in coordinates]
    subs = {k: v for k, v in table.items() if isinstance(v, dict)}
    if subs:
        rest = [k for k in table if k not in subs]
        if rest:
            raise ConfigError(f"{prefix}.{rest[0]}", "either one reference for every coordinate ([reference] with a "
                              "type) or one [reference.<coordinate>] table per coordinate, not both")
        for k in subs:
            if k not in names:
                raise ConfigError(f"{prefix}.{k}", "a tracked coordinate of the plant: " + (", ".join(names) or "none"))
        refs = tuple(make_reference(subs.get(n), f"{prefix}.{n}") for n in names)
    else:
        one = make_reference(table or None, prefix)
        refs = tuple(one for _ in names)
    return References(coordinates=tuple(coordinates), by_coordinate=refs, per_coordinate=bool(subs))
