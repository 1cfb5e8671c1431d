"""Rerun recording of a run, written with the columnar API (``send_columns``).

* Every logged scalar is an entity ``<topic>/<signal>`` on the timeline ``sim_time``; its series is named
  ``<signal> <source> [<unit>]`` (``x true [m]``, ``x measured [m]``, ``x_d reference [m]``).
* The plant's bodies are boxes under ``world/<body>`` posed by the ``/pose`` group (translation and the
  quaternion, so a motor's rotor turns), joined in the plant's order by ``world/links`` (line strips: a
  pendulum's links, the wagon's string).
* A blueprint lays it out: the 3-D view, one plot per coordinate overlaying its reference, true and
  measured value, one of friction true against estimated, one of the commands.
* The scenario (name, source file, resolved settings) and the versions are recording properties.

The same function serves the end of a run and ``mjfriction replay`` (which reads the MCAP alone).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .record import RunData

__all__ = ["write_rerun", "serve_web", "blueprint", "plot_layout", "series_colors", "body_half_size",
           "legend_corner"]

PALETTE = ((31, 119, 180), (214, 39, 40), (44, 160, 44), (255, 127, 14), (148, 103, 189), (140, 86, 75),
           (227, 119, 194), (23, 190, 207))
"""Matplotlib's tab10 without its grey and olive: the series of one plot drawn in these, in order."""

_SOURCE = {"/state/true": "true", "/state/measured": "measured", "/reference": "reference",
           "/command": "command", "/friction/true": "true", "/friction/estimate": "estimate"}


def _entity(topic: str, name: str) -> str:
    return f"{topic.strip('/')}/{name}"


def plot_layout(run: RunData) -> list[tuple[str, list[str]]]:
    """The blueprint's time-series plots for the signals ``run`` holds: ``(name, entity paths)`` of one plot
    per coordinate (its reference, true and measured value), friction true vs estimated, the commands."""
    sig = run.signals
    plots = []
    for c in [n for n in sig.get("/state/true", {}) if n != "t"]:
        contents = [_entity("/state/true", c)]
        if c in sig.get("/state/measured", {}):
            contents.append(_entity("/state/measured", c))
        if f"{c}_d" in sig.get("/reference", {}):
            contents.insert(0, _entity("/reference", f"{c}_d"))
        plots.append((c, contents))
    fr = [_entity(t, n) for t in ("/friction/true", "/friction/estimate") for n in sig.get(t, {}) if n != "t"]
    if fr:
        plots.append(("friction: true vs estimated", fr))
    if "/command" in sig:
        plots.append(("command", [_entity("/command", n) for n in sig["/command"] if n != "t"]))
    return plots


def series_colors(run: RunData) -> dict[str, tuple[int, int, int]]:
    """Entity path -> colour: the series of each plot of :func:`plot_layout` in :data:`PALETTE`'s order, so
    that no two series of a plot share a colour (Rerun's default hashes the path: F_hat and mu_hat came out
    alike)."""
    out: dict[str, tuple[int, int, int]] = {}
    for _, contents in plot_layout(run):
        for i, entity in enumerate(contents):
            out.setdefault(entity, PALETTE[i % len(PALETTE)])
    return out


def body_half_size(positions: np.ndarray) -> float:
    """Half the side (m) of the boxes drawn for the bodies: 2 % of the scene's extent, the bodies' positions
    over the run (samples, bodies, 3), at least 3 cm (6 cm boxes 8.5 m apart were lost in the view)."""
    extent = float(np.max(np.ptp(positions.reshape(-1, 3), axis=0))) if positions.size else 0.0
    return max(0.03, 0.02 * extent)


def legend_corner(run: RunData, contents: list[str]) -> str:
    """The corner of a plot its curves cross least (``"LeftTop"``, ``"RightTop"``, ``"LeftBottom"``,
    ``"RightBottom"``): the series' samples, scaled to the plot's time and value ranges, counted in a quarter of
    the plot at each corner (Rerun's own corner covered the true friction)."""
    by_entity = {_entity(t, n): (sig["t"], v) for t, sig in run.signals.items() for n, v in sig.items() if n != "t"}
    series = [by_entity[e] for e in contents if e in by_entity]
    if not series:
        return "RightBottom"
    t = np.concatenate([x for x, _ in series])
    y = np.concatenate([v for _, v in series])
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    if not len(t):
        return "RightBottom"
    u = (t - t.min()) / (np.ptp(t) or 1.0)
    w = (y - y.min()) / (np.ptp(y) or 1.0)
    counts = {"LeftTop": np.sum((u < 0.4) & (w > 0.6)), "RightTop": np.sum((u > 0.6) & (w > 0.6)),
              "LeftBottom": np.sum((u < 0.4) & (w < 0.4)), "RightBottom": np.sum((u > 0.6) & (w < 0.4))}
    return min(counts, key=lambda k: (counts[k], k))


def blueprint(run: RunData) -> rrb.Blueprint:
    """The layout (module docstring): the 3-D view beside a grid of :func:`plot_layout`'s plots."""
    plots = [rrb.TimeSeriesView(name=name, origin="/", contents=contents,
                                plot_legend=rrb.PlotLegend(corner=legend_corner(run, contents)))
             for name, contents in plot_layout(run)]
    views = [rrb.Grid(*plots)] if plots else []
    if "/pose" in run.signals:
        views.insert(0, rrb.Spatial3DView(name="plant", origin="/world", eye_controls=_eye(run.signals["/pose"])))
    return rrb.Blueprint(rrb.Horizontal(*views, column_shares=[1, 1] if len(views) == 2 else None),
                         collapse_panels=True)


def _eye(pose: dict) -> rrb.EyeControls3D:
    """The 3-D view's camera: in front of the bodies (along -y, a little above, as MuJoCo's default view),
    looking at the middle of where they go over the run, far enough to see all of it."""
    pts = np.stack([np.stack([pose[f"{b}.{a}"] for a in "xyz"], axis=1)
                    for b in dict.fromkeys(n.rsplit(".", 1)[0] for n in pose if n != "t")], axis=1).reshape(-1, 3)
    lo, hi = np.nanmin(pts, axis=0), np.nanmax(pts, axis=0)
    center = 0.5 * (lo + hi)
    d = 1.2 * max(float(np.max(hi - lo)), 0.5)
    return rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=(center + np.array([0.0, -d, 0.35 * d])).tolist(),
                             look_target=center.tolist(), eye_up=[0.0, 0.0, 1.0])


def _strips(points: np.ndarray):
    """One line strip per sample from ``points`` (samples, bodies, 3) as the Arrow array Rerun's
    ``LineStrip3D`` component holds (Rerun takes an array of its own type as it is: built here in one go,
    where a list of per-sample arrays is converted strip by strip, 2 s for 100 000 samples)."""
    import pyarrow as pa
    from rerun.components import LineStrip3DBatch

    kind = getattr(LineStrip3DBatch, "_ARROW_DATATYPE", None)  # list<fixed_size_list<float32, 3>>
    if kind is None:  # another Rerun: its own conversion
        return list(points)
    n, per = points.shape[:2]
    xyz = pa.array(np.ascontiguousarray(points, dtype=np.float32).ravel(), type=kind.value_type.value_type)
    vertices = pa.FixedSizeListArray.from_arrays(xyz, type=kind.value_type)
    return pa.ListArray.from_arrays(pa.array(np.arange(0, n * per + 1, per, dtype=np.int32)), vertices, type=kind)


def _send(rec: rr.RecordingStream, run: RunData) -> None:
    sc = run.metadata.get("scenario", {})
    if sc:
        name = json.loads(sc.get("resolved_json", "{}")).get("scenario", {}).get("name", "")
        rec.send_property("scenario", rr.AnyValues(name=name, file=sc.get("file", ""),
                                                   resolved_json=sc.get("resolved_json", "")))
    if run.metadata.get("versions"):
        rec.send_property("versions", rr.AnyValues(**{k.replace("-", "_"): v
                                                      for k, v in run.metadata["versions"].items()}))
    colors = series_colors(run)
    for topic, sig in run.signals.items():
        t = sig["t"]
        times = [rr.TimeColumn("sim_time", duration=t)]
        if topic == "/pose":
            bodies = list(dict.fromkeys(n.rsplit(".", 1)[0] for n in sig if n != "t"))  # the plant's order
            path = []
            half = body_half_size(np.stack([np.stack([sig[f"{b}.{ax}"] for ax in "xyz"], axis=1) for b in bodies],
                                           axis=1))
            for b in bodies:
                xyz = np.stack([sig[f"{b}.{ax}"] for ax in "xyz"], axis=1)
                path.append(xyz)
                rec.log(f"world/{b}", rr.Boxes3D(half_sizes=[[half, half, half]]), static=True)
                if all(f"{b}.q{a}" in sig for a in "wxyz"):  # MuJoCo's (w, x, y, z) to Rerun's (x, y, z, w)
                    q = np.stack([sig[f"{b}.q{a}"] for a in "xyzw"], axis=1)
                    cols = rr.Transform3D.columns(translation=xyz, quaternion=q)
                else:  # an MCAP written before the poses carried orientations
                    cols = rr.Transform3D.columns(translation=xyz)
                rr.send_columns(f"world/{b}", indexes=times, columns=cols, recording=rec)
            if len(path) > 1:  # the bodies joined in the plant's order: a kinematic chain's links
                rec.log("world/links", rr.LineStrips3D.from_fields(radii=0.008), static=True)
                rr.send_columns("world/links", indexes=times,
                                columns=rr.LineStrips3D.columns(strips=_strips(np.stack(path, axis=1))).partition(
                                    lengths=[1] * len(t)), recording=rec)
            continue
        units = run.units.get(topic, {})
        source = _SOURCE.get(topic, topic.strip("/").replace("/", " "))
        for name, values in sig.items():
            if name == "t":
                continue
            unit = units.get(name, "")
            # the legend names the source and the unit (rad for a hinge, N·m for its friction, V for a motor)
            label = f"{name} {source}" + (f" [{unit}]" if unit else "")
            color = colors.get(_entity(topic, name))
            rec.log(_entity(topic, name), rr.SeriesLines(names=label, **({"colors": [color]} if color else {})),
                    static=True)
            rr.send_columns(_entity(topic, name), indexes=times, columns=rr.Scalars.columns(scalars=values),
                            recording=rec)


def write_rerun(run: RunData, path: str | Path | None = None, *, spawn: bool = False, connect: str | None = None,
                application_id: str = "mjfriction") -> rr.RecordingStream:
    """Write ``run`` to the ``.rrd`` file ``path``, or show it: in a spawned viewer (``spawn``) or in a viewer
    already running at the gRPC address ``connect`` (``rerun+http://host:9876/proxy``); :func:`serve_web` serves
    it to a browser."""
    rec = rr.RecordingStream(application_id)
    bp = blueprint(run)
    if spawn:
        rr.spawn(recording=rec, default_blueprint=bp)
    elif connect is not None:
        rec.connect_grpc(connect, default_blueprint=bp)
    else:
        rec.save(str(path), default_blueprint=bp)
    _send(rec, run)
    rec.flush()
    rec.disconnect()
    return rec


def serve_web(run: RunData, web_port: int = 9090, grpc_port: int = 9876,
              application_id: str = "mjfriction") -> tuple[rr.RecordingStream, str]:
    """Serve ``run`` to a browser: the recording on a gRPC server of this process (``grpc_port``) and Rerun's
    web viewer on ``web_port``. Returns the recording and the viewer's address (with ``?url=`` of the gRPC
    server, so the page opens on the run); the caller holds the recording while the page is to work (the
    server closes with it)."""
    from urllib.parse import quote

    rec = rr.RecordingStream(application_id)
    uri = rec.serve_grpc(grpc_port=grpc_port, default_blueprint=blueprint(run))
    rr.serve_web_viewer(web_port=web_port, connect_to=uri, open_browser=False)
    _send(rec, run)
    rec.flush()
    return rec, f"http://127.0.0.1:{web_port}/?url={quote(uri, safe='')}"
