"""The recorder: a run's samples collected into one array and handed to the file sinks in blocks (the groups
and their record: :mod:`mjfriction.sinks.record`).

A sample is one row of a preallocated 2-D array (column 0 the time, then each
group's signals in a fixed column range, the friction groups and the bodies'
poses last), written in place (the other signals in one assignment, the
friction and the poses by the plant into their columns: no dictionary or
array made per sample) and counted once whole: a run stopped at any moment
holds whole samples only. Every ``batch`` samples (and
at :meth:`Recorder.finish`) the rows since the previous hand-over go to each
sink's ``write_block`` (the MCAP writer serialises them and closes its chunk
there). The array grows by doubling when a run logs more than its capacity.

The recorder owns its sinks. A sink has three methods, called in this order:

* ``open(units, columns, metadata)``: the groups' signals and units, each
  group's columns in the rows, and the run's metadata records (the resolved
  scenario, versions, what the controller built) -- once, before any sample;
* ``write_block(rows)``: samples, whole rows (column 0 the time);
* ``finish(run)``: the ``"run"`` record (status, message, wall time), then
  close -- once, however the run ended (:meth:`Recorder.finish`).
"""

from __future__ import annotations

import json
import math
from operator import itemgetter

import numpy as np

from ..sinks.record import GROUPS, PLANT_GROUPS, POSE_FIELDS, RunData, record_of

__all__ = ["Recorder"]


def _getter(names: list[str]):
    """``mapping -> tuple`` of the values of ``names`` (NaN for a missing one)."""
    if not names:
        return lambda src: ()
    fast = itemgetter(*names) if len(names) > 1 else (lambda src, k=names[0]: (src[k],))

    def get(src):
        try:
            return fast(src)
        except KeyError:
            return tuple(src.get(n, math.nan) for n in names)
    return get


class Recorder:
    """Collects samples of every group into columns and hands them to the sinks in blocks.

    Parameters
    ----------
    sinks
        Where the samples go (the module docstring's three methods); the recorder opens and finishes them.
    metadata
        The run's metadata records ``name -> {key: text}``: handed to every sink at ``open`` and kept in
        :meth:`data` with the ``"run"`` record :meth:`finish` adds.
    capacity
        Samples the array holds before it grows (the loop passes the run's sample count).
    batch
        Samples per block handed to the sinks (``outputs.flush_every``).
    """

    def __init__(self, plant, sensors, controller, observer, sinks=(), *, metadata=None, capacity: int = 1024,
                 batch: int = 100):
        if batch < 1:
            raise ValueError("batch must be at least one sample")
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
            "/pose": {f"{b}.{ax}": ("m" if ax in "xyz" else "1") for b in plant.bodies for ax in POSE_FIELDS},
            "/command/applied": {n: controller.command_units[n] for n in plant.command_limits()
                                 if n in controller.command_units},
        }
        self.units = {g: {"t": "s", **u} for g, u in units.items() if u}
        # column 0 is the time of every group; each group's other signals follow, the groups in GROUPS order but
        # the friction and the poses last: the plant writes those into the row (write_friction, write_body_poses),
        # the others come as one tuple
        self.columns: dict[str, list[int]] = {}
        self._getters = []
        col = 1
        for g in (*(g for g in GROUPS if g not in PLANT_GROUPS), *PLANT_GROUPS):
            names = list(units[g])
            if g in self.units:
                self.columns[g] = [0, *range(col, col + len(names))]
                col += len(names)
            if g not in PLANT_GROUPS:
                self._getters.append(_getter(names) if g in self.units else (lambda src: ()))
        self.columns = {g: self.columns[g] for g in GROUPS if g in self.columns}  # the groups in GROUPS order
        n_fr = sum(len(units[g]) for g in PLANT_GROUPS[:3])
        n_pose = len(units["/pose"])
        self._fr = slice(col - n_pose - n_fr, col - n_pose) if n_fr else None
        self._pose = slice(col - n_pose, col) if n_pose else None
        self._k = col - n_pose - n_fr  # the tuple's length
        limits = plant.command_limits()
        self._applied = [(n, *limits[n]) for n in units["/command/applied"]]
        self._buf = np.empty((max(1, int(capacity)), col))
        self._n = 0
        self._handed = 0
        self.batch = int(batch)
        self.metadata: dict[str, dict[str, str]] = dict(metadata or {})
        if self._applied:  # the actuators' ranges: what saturation_fraction compares the command with
            self.metadata["plant"] = {**self.metadata.get("plant", {}), "command_limits_json": json.dumps(
                {n: [lo, hi] for n, lo, hi in self._applied})}
        self.sinks = list(sinks)
        self._finished = False
        for s in self.sinks:
            s.open(self.units, self.columns, self.metadata)

    def sample(self, t, plant, true, y, r, u, est) -> None:
        """Record one sample at time ``t``: the ``plant``'s readout, the ``true`` signals, the measurements ``y``, the
        reference ``r``, the commands ``u`` (and the ones MuJoCo applies, clamped) and the observer's estimate
        ``est``."""
        g = self._getters
        row = (t, *g[0](true), *g[1](y), *g[2](r), *g[3](u), *g[4](est or {}),
               *((min(max(u[n], lo), hi) for n, lo, hi in self._applied) if self._applied else ()))  # MuJoCo's clamp
        if self._n == len(self._buf):
            self._buf = np.concatenate([self._buf, np.empty_like(self._buf)])
        out = self._buf[self._n]
        out[:self._k] = row
        if self._fr is not None:
            plant.write_friction(out[self._fr])
        if self._pose is not None:
            plant.write_body_poses(out[self._pose].reshape(-1, 7))
        self._n += 1  # the sample counts once its row is whole: a run stopped at any moment holds whole samples
        if self._n - self._handed >= self.batch:
            self._hand_over()

    def _hand_over(self) -> None:
        if self._n > self._handed:
            block = self._buf[self._handed:self._n]
            self._handed = self._n
            for s in self.sinks:
                s.write_block(block)

    def finish(self, status: str, message: str = "", wall_time_s: float | None = None) -> None:
        """End the record (once): hand the last rows over, add the ``"run"`` record (``status`` "ok",
        "diverged" or "interrupted", ``message``, the loop's wall time) and finish every sink, each one
        even if another failed."""
        if self._finished:
            return
        self._finished = True
        run = {"status": status, "message": message}
        if wall_time_s is not None:
            run["wall_time_s"] = f"{wall_time_s:.6f}"
        self.metadata["run"] = run
        try:
            self._hand_over()
        finally:
            errors = []
            for s in self.sinks:
                try:
                    s.finish(run)
                except BaseException as e:  # noqa: BLE001 - every sink is finished; the first error is raised
                    errors.append(e)
            if errors:
                raise errors[0]

    def data(self) -> RunData:
        """The record: one array per signal (copies, the record's own array stays private) and the metadata."""
        return record_of(self._buf[:self._n], self.units, self.columns, self.metadata)
