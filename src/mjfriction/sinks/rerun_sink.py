"""Rerun recording of a run, written with the columnar API (``send_columns``).

Every logged scalar becomes an entity ``<topic>/<signal>`` on the timeline
``sim_time``, its series named ``<signal> [<unit>]`` with the unit the log
carries (each coordinate in its own unit); the plant's bodies are boxes under ``world/<body>`` whose
translations come from the ``/pose`` group, joined in the plant's order by ``world/links`` (line strips:
a pendulum's links, the wagon's string).  The same function serves the
end of a run and ``mjfriction replay`` (which reads the MCAP alone).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from .recorder import RunData

__all__ = ["write_rerun"]


def _send(rec: rr.RecordingStream, run: RunData) -> None:
    for topic, sig in run.signals.items():
        t = sig["t"]
        times = [rr.TimeColumn("sim_time", duration=t)]
        if topic == "/pose":
            bodies = list(dict.fromkeys(n.rsplit(".", 1)[0] for n in sig if n != "t"))  # the plant's order
            path = []
            for b in bodies:
                xyz = np.stack([sig[f"{b}.{ax}"] for ax in "xyz"], axis=1)
                path.append(xyz)
                rec.log(f"world/{b}", rr.Boxes3D(half_sizes=[[0.03, 0.03, 0.03]]), static=True)
                rr.send_columns(f"world/{b}", indexes=times, columns=rr.Transform3D.columns(translation=xyz),
                                recording=rec)
            if len(path) > 1:  # the bodies joined in the plant's order: a kinematic chain's links
                strips = np.stack(path, axis=1)  # (samples, bodies, 3)
                rec.log("world/links", rr.LineStrips3D.from_fields(radii=0.008), static=True)
                rr.send_columns("world/links", indexes=times,
                                columns=rr.LineStrips3D.columns(strips=list(strips)).partition(lengths=[1] * len(t)),
                                recording=rec)
            continue
        units = run.units.get(topic, {})
        for name, values in sig.items():
            if name == "t":
                continue
            path = f"{topic.strip('/')}/{name}"
            unit = units.get(name, "")
            # the legend carries the signal's unit (rad for a hinge, N·m for its friction, V for a motor input)
            rec.log(path, rr.SeriesLines(names=f"{name} [{unit}]" if unit else name), static=True)
            rr.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=values), recording=rec)


def write_rerun(run: RunData, path: str | Path | None = None, *, spawn: bool = False,
                application_id: str = "mjfriction") -> None:
    """Write ``run`` to the ``.rrd`` file ``path``, or show it in a spawned viewer."""
    rec = rr.RecordingStream(application_id)
    if spawn:
        rr.spawn(recording=rec)
    else:
        rec.save(str(path))
    _send(rec, run)
    rec.flush()
    rec.disconnect()
