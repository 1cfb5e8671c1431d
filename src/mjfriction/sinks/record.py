"""The record of a run, grouped like the MCAP channels: what the recorder hands every sink and every reader
(:func:`~mjfriction.run.runner.read_run`, :func:`~mjfriction.sinks.mcap_sink.read_mcap`) returns.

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
``/pose``              world poses of the bodies (position, quaternion)
====================== ==================================================
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["RunData", "GROUPS", "PLANT_GROUPS", "POSE_FIELDS", "record_of"]

GROUPS = ("/state/true", "/state/measured", "/reference", "/command", "/friction/true",
          "/friction/estimate", "/friction/state", "/friction/mode", "/pose", "/command/applied")
"""The logged groups, in column order. ``/command`` is the command as the controller asked it,
``/command/applied`` (the commands whose actuator has a ``ctrlrange`` only) as MuJoCo applies it: clamped."""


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
        MCAP metadata records (resolved scenario, versions, status), as MCAP stores them: text. Typed
        values: :attr:`run` (the status and the wall time as a number), ``json.loads`` of the ``*_json``
        entries.
    """

    signals: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    units: dict[str, dict[str, str]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    def __getitem__(self, topic: str) -> dict[str, np.ndarray]:
        return self.signals[topic]

    @property
    def run(self) -> dict:
        """The ``run`` record typed: ``status`` and ``message`` (text), ``wall_time_s`` (s, a float; None when
        not recorded). MCAP metadata values are strings by the format's definition, hence this view."""
        rec = self.metadata.get("run", {})
        wall = rec.get("wall_time_s")
        return {"status": rec.get("status", ""), "message": rec.get("message", ""),
                "wall_time_s": float(wall) if wall not in (None, "") else None}

    def to_dataframe(self, topic: str | None = None):
        """The signals as a ``pandas.DataFrame`` indexed by the time ``t`` (s): one topic's columns, or (``None``)
        every topic's, with ``(topic, signal)`` column pairs (``df["/state/true", "x"]``). Units are in
        ``df.attrs["units"]``. Needs pandas (``pip install 'mjfriction[dataframe]'``)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("RunData.to_dataframe needs pandas: pip install 'mjfriction[dataframe]'") from None
        topics = [topic] if topic is not None else list(self.signals)
        for tp in topics:
            if tp not in self.signals:
                raise KeyError(f"no topic {tp!r} in this run (it has {', '.join(self.signals)})")
        frames = {tp: pd.DataFrame({n: v for n, v in self.signals[tp].items() if n != "t"},
                                   index=pd.Index(self.signals[tp]["t"], name="t")) for tp in topics}
        if topic is not None:
            df = frames[topic]
            df.attrs["units"] = {n: u for n, u in self.units.get(topic, {}).items() if n != "t"}
            return df
        df = pd.concat(frames, axis=1, names=["topic", "signal"])
        df.attrs["units"] = {(tp, n): u for tp in topics for n, u in self.units.get(tp, {}).items() if n != "t"}
        return df


PLANT_GROUPS = ("/friction/true", "/friction/state", "/friction/mode", "/pose")
"""The groups the plant writes into the recorder's row itself (their columns last, in this order:
:class:`mjfriction.run.recorder.Recorder`)."""

POSE_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz")
"""Each body's fields in ``/pose``: world position (m) and orientation quaternion (MuJoCo's ``w, x, y, z``)."""


def record_of(rows: np.ndarray, units: dict[str, dict[str, str]], columns: dict[str, list[int]],
              metadata: dict[str, dict[str, str]]) -> RunData:
    """The :class:`RunData` of recorder rows: each group's signals (``units[group]``'s names, in order) from
    its ``columns`` (copies), and a copy of the metadata: the recorder's
    :meth:`~mjfriction.run.recorder.Recorder.data`, and the file worker's record of the blocks it was handed."""
    sig = {g: {n: rows[:, c].copy() for n, c in zip(units[g], cols, strict=True)} for g, cols in columns.items()}
    return RunData(signals=sig, units=units, metadata={k: dict(v) for k, v in metadata.items()})
