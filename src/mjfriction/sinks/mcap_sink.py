"""MCAP log of a run: one JSON channel per signal group, written while the run proceeds.

* Messages are JSON objects ``{"t": ..., "<signal>": ...}`` stamped with the
  simulation time (``log_time = publish_time = t`` in ns) on channels with a
  JSON schema; channel metadata carry the units (``"units"``: JSON object).
  No field name has a dot (the separator of Foxglove's message paths): a
  signal ``<a>.<b>`` (a body's coordinate ``wagon.x``, a joint's friction
  state ``wagon_slide.mode``) is the field ``b`` of a nested object ``a``
  (``/pose.wagon.x`` in Foxglove); :func:`read_mcap` joins them back.
* ``/tf``: the bodies' poses as ``foxglove.FrameTransforms`` (Foxglove's
  JSON schema: parent frame ``world``, one child frame per body), so that a
  3-D panel shows the plant moving.
* Attachments: the MJCF as compiled (``model.xml``), the scenario file as
  given (``scenario.toml``) and resolved (``scenario.resolved.json``).
* MCAP metadata records: ``scenario`` (resolved TOML and source file),
  ``versions`` (package versions), ``run`` (status and message, written at
  the end).
* The recorder hands the sink its samples in blocks of ``flush_every``
  (``outputs.flush_every``); each block is serialised (sample by sample, one
  message per channel, as a per-sample writer would), and the chunk is closed
  and written through to the operating system at its end, a sample boundary:
  a writer killed outright (``kill -9``, power aside) loses at most the last
  ``flush_every`` samples, and what survives is whole samples. A run stopped
  by SIGINT/SIGTERM finishes the file (summary section included) before
  exiting.
* A row whose values are all finite is formatted by a template made once per
  channel (the text ``json.dumps`` writes, ``float.__repr__`` of each value);
  a row with a NaN or an infinity goes through ``json.dumps`` with those
  values as ``null``.

:func:`read_mcap` reads a run back (falling back to streaming the complete
chunks of a truncated file).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from .recorder import RunData

__all__ = ["McapSink", "read_mcap", "FRAME_TRANSFORMS_SCHEMA"]

_VEC3 = {"type": "object", "title": "foxglove.Vector3", "properties": {a: {"type": "number"} for a in "xyz"}}
FRAME_TRANSFORMS_SCHEMA = {
    "title": "foxglove.FrameTransforms", "description": "An array of FrameTransform messages", "type": "object",
    "properties": {"transforms": {"type": "array", "description": "Array of transforms", "items": {
        "title": "foxglove.FrameTransform", "description": "A transform between two reference frames in 3D space",
        "type": "object", "properties": {
            "timestamp": {"type": "object", "title": "time", "description": "Timestamp of transform", "properties": {
                "sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0,
                                                                   "maximum": 999999999}}},
            "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
            "child_frame_id": {"type": "string", "description": "Name of the child frame"},
            "translation": {**_VEC3, "description": "Translation component of the transform"},
            "rotation": {"type": "object", "title": "foxglove.Quaternion",
                         "description": "Rotation component of the transform",
                         "properties": {a: {"type": "number"} for a in "xyzw"}}}}}}}
"""Foxglove's ``foxglove.FrameTransforms`` JSON schema (foxglove-sdk ``schemas/jsonschema/FrameTransforms.json``)."""


def _nested(units: dict[str, str]) -> tuple[list[int], str, dict]:
    """For a group's signals (name -> unit): their order with each ``a.b`` nested under ``a``, the JSON
    template of a row in that order (``%r`` per value) and the JSON schema's properties."""
    names = list(units)
    groups: dict[str, list[tuple[int, str]]] = {}
    for i, n in enumerate(names):
        head, _, tail = n.partition(".")
        groups.setdefault(head if tail else n, []).append((i, tail))
    order, parts, props = [], [], {}
    for head, members in groups.items():
        key = json.dumps(head).replace("%", "%%")
        if len(members) == 1 and not members[0][1]:
            order.append(members[0][0])
            parts.append(f"{key}: %r")
            props[head] = {"type": "number", "description": f"unit: {units[head]}"}
        else:
            order.extend(i for i, _ in members)
            inner = ", ".join(json.dumps(t).replace("%", "%%") + ": %r" for _, t in members)
            parts.append(f"{key}: {{{inner}}}")
            props[head] = {"type": "object", "properties": {
                t: {"type": "number", "description": f"unit: {units[f'{head}.{t}']}"} for _, t in members}}
    return order, "{" + ", ".join(parts) + "}", props


def _nest_values(names: list[str], values) -> dict:
    out: dict = {}
    for n, x in zip(names, values, strict=True):
        head, _, tail = n.partition(".")
        v = x if math.isfinite(x) else None
        if tail:
            out.setdefault(head, {})[tail] = v
        else:
            out[n] = v
    return out


class McapSink:
    """Live MCAP writer (see the module docstring)."""

    def __init__(self, path: str | Path, *, flush_every: int = 100, chunk_size: int = 1 << 26,
                 attachments: list[tuple[str, str, bytes]] = ()):
        if flush_every < 1:
            raise ValueError("flush_every must be at least one sample")
        self.path = Path(path)
        self._f = open(self.path, "wb")
        # chunk_size (64 MiB) only bounds a chunk of very wide blocks; chunks end at a block's end (a sample boundary)
        self._w = Writer(self._f, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._w.start(profile="", library="mjfriction")
        self._plan: list[tuple[int, list[int], list[str], str]] = []
        self.flush_every = flush_every
        self._attachments = list(attachments)
        self._frames: tuple | None = None
        self._closed = False

    def open(self, units: dict[str, dict[str, str]], columns: dict[str, list[int]],
             metadata: dict[str, dict[str, str]] | None = None) -> None:
        """Write the ``metadata`` records and the attachments, register one channel per group;
        ``columns[topic]`` are its columns in the recorder's rows."""
        for name, data in (metadata or {}).items():
            self._w.add_metadata(name, data)
        for name, media_type, data in self._attachments:
            self._w.add_attachment(create_time=0, log_time=0, name=name, media_type=media_type, data=data)
        for topic, u in units.items():
            names = list(u)
            order, template, props = _nested(u)
            schema = {"type": "object", "title": topic, "properties": props}
            sid = self._w.register_schema(name=topic, encoding="jsonschema", data=json.dumps(schema).encode())
            cid = self._w.register_channel(
                topic=topic, message_encoding="json", schema_id=sid,
                metadata={"units": json.dumps(u, ensure_ascii=False)})
            self._plan.append((cid, [columns[topic][i] for i in order], [names[i] for i in order], template))
            if topic == "/pose":
                self._add_frames(names, columns[topic])
        self._f.flush()

    def _add_frames(self, names: list[str], cols: list[int]) -> None:
        """The ``/tf`` channel of ``foxglove.FrameTransforms`` from the ``/pose`` columns."""
        bodies = list(dict.fromkeys(n.split(".", 1)[0] for n in names if "." in n))
        idx = {n: c for n, c in zip(names, cols, strict=True)}
        if not all(f"{b}.{f}" in idx for b in bodies for f in ("x", "y", "z", "qw", "qx", "qy", "qz")):
            return
        sid = self._w.register_schema(name="foxglove.FrameTransforms", encoding="jsonschema",
                                      data=json.dumps(FRAME_TRANSFORMS_SCHEMA).encode())
        cid = self._w.register_channel(topic="/tf", message_encoding="json", schema_id=sid)
        one = ('{"timestamp": {"sec": %d, "nsec": %d}, "parent_frame_id": "world", "child_frame_id": ' + "%s"
               ', "translation": {"x": %r, "y": %r, "z": %r}, "rotation": {"x": %r, "y": %r, "z": %r, "w": %r}}')
        parts = [one.replace("%s", json.dumps(b).replace("%", "%%")) for b in bodies]
        cols_tf = [idx[f"{b}.{f}"] for b in bodies for f in ("x", "y", "z", "qx", "qy", "qz", "qw")]
        self._frames = (cid, cols_tf, len(bodies), '{"transforms": [' + ", ".join(parts) + "]}")

    def write_block(self, rows: np.ndarray) -> None:
        """Write samples ``rows`` (recorder rows, column 0 the time) and close the chunk at their end."""
        ns = np.rint(rows[:, 0] * 1e9).astype(np.int64).tolist()
        per_channel = []
        for cid, cols, names, template in self._plan:
            block = rows[:, cols]
            finite = np.isfinite(block).all(axis=1).tolist()
            payloads = [(template % tuple(v) if ok else json.dumps(_nest_values(names, v))).encode()
                        for v, ok in zip(block.tolist(), finite, strict=True)]
            per_channel.append((cid, payloads))
        if self._frames is not None:
            cid, cols, nb, template = self._frames
            block = rows[:, cols]
            payloads = []
            for t, v in zip(ns, block.tolist(), strict=True):
                sec, nsec = divmod(t, 1_000_000_000)
                vals = []
                for b in range(nb):
                    vals += [sec, nsec, *v[7 * b:7 * b + 7]]
                payloads.append((template % tuple(vals)).encode())
            per_channel.append((cid, payloads))
        add = self._w.add_message
        for i, t in enumerate(ns):  # sample by sample, every channel: the order a per-sample writer gives
            for cid, payloads in per_channel:
                add(cid, log_time=t, data=payloads[i], publish_time=t)
        self._w.flush()  # closes the chunk, writes it and its message indexes, flushes the stream

    def finish(self, run: dict[str, str] | None = None) -> None:
        """Write the ``"run"`` record (status, message, wall time), the summary section and the footer."""
        if not self._closed:
            self._closed = True
            try:
                if run is not None:
                    self._w.add_metadata("run", run)
                self._w.finish()
            finally:
                self._f.close()


_DERIVED = ("/tf",)  # channels made from others (the poses as frame transforms): not read back


def _flat(m):
    """A message's nested objects back to dotted signal names (``{"wagon": {"x": 1}}`` -> ``wagon.x``)."""
    if not isinstance(m, dict) or not any(isinstance(v, dict) for v in m.values()):
        return m
    out = {}
    for k, v in m.items():
        if isinstance(v, dict):
            out.update({f"{k}.{kk}": vv for kk, vv in v.items()})
        else:
            out[k] = v
    return out


def read_mcap(path: str | Path) -> RunData:
    """Read a run's MCAP back into :class:`RunData` (works on a truncated file too)."""
    path = Path(path)
    rows: dict[str, list[dict]] = {}
    units: dict[str, dict[str, str]] = {}
    metadata: dict[str, dict[str, str]] = {}
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                if channel.topic in _DERIVED:
                    continue
                units.setdefault(channel.topic, json.loads(channel.metadata.get("units", "{}")))
                rows.setdefault(channel.topic, []).append(_flat(json.loads(message.data)))
            for md in reader.iter_metadata():
                metadata[md.name] = dict(md.metadata)
    except Exception:  # noqa: BLE001 - a truncated file fails in the reader in many ways: stream its whole records
        rows, units, metadata = {}, {}, {}
        channels: dict[int, Channel] = {}
        with open(path, "rb") as f:
            try:
                for rec in StreamReader(f, skip_magic=False).records:
                    if isinstance(rec, Channel):
                        if rec.topic not in _DERIVED:
                            channels[rec.id] = rec
                            units.setdefault(rec.topic, json.loads(rec.metadata.get("units", "{}")))
                    elif isinstance(rec, Message) and rec.channel_id in channels:
                        rows.setdefault(channels[rec.channel_id].topic, []).append(_flat(json.loads(rec.data)))
                    elif isinstance(rec, Metadata):
                        metadata[rec.name] = dict(rec.metadata)
                    elif isinstance(rec, Schema):
                        pass
            except Exception:  # noqa: BLE001 - the incomplete tail, whatever the reader makes of it
                pass
    signals = {}
    for topic, msgs in rows.items():
        if not all(isinstance(m, dict) for m in msgs):
            raise ValueError(f"messages of {topic} are not JSON objects of named numbers")
        names = list(units.get(topic) or msgs[0].keys())
        for m in msgs:
            for n in names:
                v = m.get(n)
                if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                    raise ValueError(f"{topic}.{n} holds {type(v).__name__} values, not numbers")
        signals[topic] = {
            n: np.array([np.nan if m.get(n) is None else m.get(n) for m in msgs], dtype=float) for n in names
        }
    return RunData(signals=signals, units=units, metadata=metadata)
