"""In-memory record of a run, grouped like the MCAP channels, forwarded to live sinks.

Groups (MCAP topic -> content):

====================== ==================================================
``/state/true``        the plant's true signals (its contract's ``signals``)
``/state/measured``    the sensors' outputs
``/reference``         desired trajectory of every tracked coordinate
``/command``           controller outputs (held by ZOH)
``/friction/true``     true friction force per frictional joint
``/friction/estimate`` observer estimate (if an observer runs)
``/friction/state``    internal friction states (Dahl/LuGre ``z``, ...)
``/friction/mode``     stick (1) / slip (0) mode of static laws
``/pose``              world positions of the plant's bodies (3-D replay)
====================== ==================================================
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Recorder", "RunData", "GROUPS"]

GROUPS = ("/state/true", "/state/measured", "/reference", "/command", "/friction/true",
          "/friction/estimate", "/friction/state", "/friction/mode", "/pose")


@dataclass
class RunData:
    """Logged signals of a run.

    Attributes
    ----------
    signals : dict[str, dict[str, numpy.ndarray]]
        ``signals[topic][name]``, each of shape ``(n_samples,)``; every group has ``"t"`` (s).
    units : dict[str, dict[str, str]]
        Unit of every signal.
    metadata : dict[str, dict[str, str]]
        MCAP metadata records (resolved scenario, versions, status).
    """

    signals: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    units: dict[str, dict[str, str]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    def __getitem__(self, topic: str) -> dict[str, np.ndarray]:
        return self.signals[topic]


class Recorder:
    """Collects samples of every group and forwards each to the live sinks."""

    def __init__(self, plant, sensors, controller, observer, sinks=()):
        fr = plant.friction_units()
        signal_units = plant.contract.signal_units
        units = {
            "/state/true": signal_units,
            "/state/measured": {n: signal_units[n] for n in sensors.params},
            "/reference": plant.contract.reference_units,
            "/command": dict(controller.command_units),
            "/friction/true": fr["force"],
            "/friction/estimate": dict(observer.estimate_units) if observer is not None else {},
            "/friction/state": fr["state"],
            "/friction/mode": fr["mode"],
            "/pose": {f"{b}.{ax}": "m" for b in plant.bodies for ax in "xyz"},
        }
        self.units = {g: {"t": "s", **u} for g, u in units.items() if u}
        self._rows: dict[str, list[list[float]]] = {g: [] for g in self.units}
        self._names = {g: list(u) for g, u in self.units.items()}
        self.sinks = list(sinks)
        for s in self.sinks:
            s.open(self.units)

    def sample(self, t, plant, true, y, r, u, est) -> None:
        fr = plant.friction_signals()
        pose = plant.body_positions().reshape(-1)
        values = {"/state/true": true, "/state/measured": y, "/reference": r, "/command": u,
                  "/friction/true": fr["force"], "/friction/estimate": est or {},
                  "/friction/state": fr["state"], "/friction/mode": fr["mode"],
                  "/pose": dict(zip(self._names.get("/pose", ["t"])[1:], pose))}
        for g, names in self._names.items():
            src = values[g]
            row = [t] + [float(src.get(n, np.nan)) for n in names[1:]]
            self._rows[g].append(row)
            for s in self.sinks:
                s.write(g, names, row)
        for s in self.sinks:
            s.end_sample()

    def close(self) -> None:
        for s in self.sinks:
            s.close()

    def data(self, metadata=None) -> RunData:
        """The record; a run stopped in the middle of a sample keeps only its whole samples."""
        sig = {}
        n = min((len(r) for r in self._rows.values()), default=0)
        for g, rows in self._rows.items():
            arr = np.asarray(rows[:n], dtype=float).reshape(-1, len(self._names[g]))
            sig[g] = {n: arr[:, i].copy() for i, n in enumerate(self._names[g])}
        return RunData(signals=sig, units=self.units, metadata=dict(metadata or {}))
