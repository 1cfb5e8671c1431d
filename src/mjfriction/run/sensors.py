"""Sensor models: additive seeded noise, quantisation and an optional one-sample delay.

A measured value is ``q * round((y + n)/q)`` with ``n ~ N(0, noise_std^2)``
(noise before the converter, then the converter's resolution ``q``; ``q = 0``
means no quantisation).  With ``delay = 1`` the controller sees the value of
the previous sample.  All noise comes from one ``numpy.random.Generator``
seeded by the scenario, drawn in a fixed order, so the same seed gives the
same measurements bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..params import build, param

__all__ = ["SensorParams", "Sensors"]


@dataclass(frozen=True)
class SensorParams:
    """One measured signal."""

    quantization: float = param(0.0, unit="signal unit", source="scenario", doc="resolution q (0: none)", min=0.0)
    noise_std: float = param(
        0.0, unit="signal unit", source="scenario", doc="standard deviation of additive Gaussian noise", min=0.0
    )
    delay: int = param(0, unit="samples", source="scenario", doc="transport delay in control samples", min=0, max=1)


class Sensors:
    """The measured signals of a run: one :class:`SensorParams` per plant signal."""

    def __init__(self, params: Mapping[str, SensorParams], rng: np.random.Generator):
        self.params = dict(params)
        self.rng = rng
        self._previous: dict[str, float] | None = None
        self._normals: list[float] = []  # standard normals drawn ahead, consumed from the end

    _AHEAD = 1024
    """Standard normals drawn at once: ``rng.standard_normal(n)`` gives the numbers ``n`` scalar draws give,
    in order (NumPy's Generator; tested), at a fraction of the cost per number."""

    def _normal(self) -> float:
        if not self._normals:
            self._normals = self.rng.standard_normal(self._AHEAD).tolist()[::-1]
        return self._normals.pop()

    @classmethod
    def from_table(cls, table: Mapping, available: Mapping[str, str], rng: np.random.Generator,
                   prefix: str = "sensors") -> Sensors:
        """Build from the ``[sensors.<signal>]`` tables; ``available`` maps signal -> unit."""
        params = {}
        for name, sub in (table or {}).items():
            if name not in available:
                raise ConfigError(f"{prefix}.{name}", "a measurable signal: " + ", ".join(available))
            if not isinstance(sub, Mapping):
                raise ConfigError(f"{prefix}.{name}", "a table", got=sub, has_got=True)
            params[name] = build(SensorParams, sub, f"{prefix}.{name}")
        for name in available:
            params.setdefault(name, SensorParams())
        return cls(params, rng)

    @staticmethod
    def default() -> SensorParams:
        """An ideal sensor (no noise, no quantisation, no delay)."""
        return SensorParams()

    def reset(self) -> None:
        self._previous = None

    def measure(self, true: Mapping[str, float]) -> dict[str, float]:
        """Measured values of the configured signals from the true ones."""
        now = {}
        for name, p in self.params.items():
            y = true[name]
            if p.noise_std > 0.0:
                y = y + p.noise_std * self._normal()
            if p.quantization > 0.0:
                # numpy.round's result (half to even, -0.0 kept) by Python's round, exact below 2**52
                k = y / p.quantization
                y = p.quantization * ((float(round(k)) or math.copysign(0.0, k)) if -4.5e15 < k < 4.5e15
                                      else float(np.round(k)))
            now[name] = y
        prev = self._previous if self._previous is not None else now
        self._previous = now
        return {name: (prev[name] if p.delay else now[name]) for name, p in self.params.items()}
