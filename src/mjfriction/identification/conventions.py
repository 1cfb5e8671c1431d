"""BAM's conventions for a measured log on the simulated bench: what the bench runs at (the supply, the PD
damping, the goals after the command latency, the physics steps per sample) and how a replay is scored.

Shared by the readable reference (:mod:`.bench`, a plant per bench stepped by ``mj_step``) and the C bench
(:mod:`.replay`), so that both replay the same conditions (``shared/reference/sts3215/README.md``, "How BAM
scores a log").
"""

from __future__ import annotations

import math

import numpy as np

from ..actuators.actuator import Actuator
from ..errors import ConfigError
from .logs import MeasuredLog

__all__ = ["supply", "damping", "delayed_goal", "substeps", "log_mae", "DIVERGED_MAE"]


def supply(log: MeasuredLog, actuator: Actuator) -> float:
    """The supply (V) ``actuator`` runs at on ``log``'s bench: in voltage mode the params file's, else the log's
    (never another servo's default: refused where neither gives one); BAM's PD firmwares their own (the
    description's where the file gives none; 0 for torque_pd without one)."""
    if actuator.mode == "voltage":
        vin = actuator.vin if actuator.vin is not None else log.vin
        if vin is None:
            default = f" (the description's {actuator.default_vin:g} V is no measured supply of this log)" \
                if actuator.default_vin else ""
            raise ConfigError("vin", "the supply the log ran at (its vin field), or plant.vin in the params file"
                              + default, file=str(log.path))
        return vin
    vin = actuator.vin if actuator.vin is not None else actuator.default_vin
    if vin is None:
        if actuator.mode != "torque_pd":
            raise ConfigError("vin", "the actuator's supply voltage (plant.vin in the params file)",
                              file=str(log.path))
        vin = 0.0
    return vin


def damping(log: MeasuredLog, actuator: Actuator) -> float:
    """The PD modes' damping on ``log``'s bench: the params file's, else the log's, else the description's."""
    return actuator.damping if actuator.damping is not None else \
        log.damping if log.damping is not None else actuator.default_damping


def delayed_goal(log: MeasuredLog, latency: float) -> np.ndarray:
    """The goals as the loop sees them after ``latency`` s (a whole number of samples; the first goal held
    before the first one arrives)."""
    n = int(round(latency / log.dt))
    if abs(n * log.dt - latency) > 1e-9 + 1e-6 * latency:
        raise ValueError(f"{log.path}: latency {latency:g} s is not a whole number of samples of {log.dt:g} s")
    if n == 0:
        return log.goal
    return np.concatenate([np.full(min(n, log.n), log.goal[0]), log.goal[: max(log.n - n, 0)]])


def substeps(h: float, periods) -> int:
    """The physics steps per sample of a physics step ``h`` (s) that divides every sample period in ``periods``
    (s; the count of the shortest); a ConfigError on ``--physics-dt`` otherwise (not finite, not > 0, no divisor)."""
    periods = sorted({float(p) for p in periods})
    counts = [round(p / h) if math.isfinite(h) and h > 0.0 else 0 for p in periods]
    if not counts or any(n < 1 or abs(n * h - p) > 1e-9 * p for n, p in zip(counts, periods, strict=True)):
        raise ConfigError("--physics-dt", "a physics step in s that divides every log's sample period ("
                          + ", ".join(f"{p:g} s" for p in periods) + ")", got=h, has_got=True)
    return counts[0]


DIVERGED_MAE = math.pi
"""rad: the error of a log whose simulation diverged (worse than any run that does not: half a turn)."""


def log_mae(log: MeasuredLog, simulated: np.ndarray) -> float:
    """Mean absolute position error of one log (rad), every sample counted; :data:`DIVERGED_MAE` where the
    simulation diverged (NaN samples)."""
    err = np.abs(simulated - log.position)
    return DIVERGED_MAE if np.isnan(err).any() else float(np.mean(err))
