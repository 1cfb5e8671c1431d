"""MCAP log of a run: one JSON channel per signal group, written while the run proceeds.

* Written by Foxglove's compiled SDK (``foxglove-sdk``, Rust underneath: about a fifth of the ``mcap``
  package's cost per message), in an SDK context of its own per run; the ``mcap`` package's pure-Python
  writer (``writer="mcap"``) writes the same records and is the tests' independent reference, and what a
  run uses where the SDK is not installed. The ``mcap`` package reads.
* Messages are JSON objects ``{"t": ..., "<signal>": ...}`` stamped with the
  simulation time (``log_time = publish_time = t`` in ns) on channels with a
  JSON schema (named after the topic); channel metadata carry the units
  (``"units"``: JSON object). No field name has a dot (the separator of
  Foxglove's message paths): a signal ``<a>.<b>`` (a body's coordinate
  ``wagon.x``, a joint's friction state ``wagon_slide.mode``) is the field
  ``b`` of a nested object ``a`` (``/pose.wagon.x`` in Foxglove);
  :func:`read_mcap` joins them back.
* ``/tf``: the bodies' poses as ``foxglove.FrameTransforms`` (Foxglove's
  JSON schema: parent frame ``world``, one child frame per body), so that a
  3-D panel shows the plant moving.
* Attachments: the MJCF as compiled (``model.xml``), the scenario file as
  given (``scenario.toml``) and resolved (``scenario.resolved.json``).
* MCAP metadata records: ``scenario`` (resolved TOML and source file),
  ``versions`` (package versions), ``run`` (status and message, written at
  the end).
* The recorder hands the sink its samples in blocks of ``flush_every``
  (``outputs.flush_every``; a live view's blocks are smaller, and the chunk
  still closes every ``flush_every`` samples); each block is serialised
  (sample by sample, one message per channel, as a per-sample writer would),
  and the chunk is closed and written through to the operating system at its
  end, a sample boundary (the SDK's ``MCAPWriter.flush``: it finishes the
  chunk and flushes its file): a writer killed outright (``kill -9``, power
  aside) loses at most the last ``flush_every`` samples, and what survives is
  whole samples. A run stopped by SIGINT/SIGTERM finishes the file (summary
  section included) before exiting.
* A block is formatted per channel at once: orjson (compiled) writes every
  value's JSON text (the shortest text that reads back as the same double;
  ``null`` for a NaN or an infinity), and one ``%``-formatting puts them into
  the channel's row template (made once). The reference writer formats row by
  row with ``float.__repr__`` (``json.dumps`` with ``null`` for a row with a
  NaN or an infinity): the texts of a few exponents differ (``0.00001`` for
  ``1e-05``), the values read back are the same doubles.

:func:`read_mcap` reads a run back (falling back to streaming the complete
chunks of a truncated file); :func:`mjfriction.read_run` reads the column
sidecar beside it where that matches (:mod:`mjfriction.sinks.columns`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from ..errors import ConfigError
from .columns import mcap_statistics
from .record import RunData

__all__ = ["McapSink", "read_mcap", "IncompleteRunWarning", "FRAME_TRANSFORMS_SCHEMA", "WRITERS", "default_writer"]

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


def _nested(units: dict[str, str], value: str = "%r") -> tuple[list[int], str, dict]:
    """For a group's signals (name -> unit): their order with each ``a.b`` nested under ``a``, the JSON
    template of a row in that order (``value`` per value: ``%r``, or ``%s`` for a value's JSON text) and the
    JSON schema's properties."""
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
            parts.append(f"{key}: {value}")
            props[head] = {"type": "number", "description": f"unit: {units[head]}"}
        else:
            order.extend(i for i, _ in members)
            inner = ", ".join(json.dumps(t).replace("%", "%%") + ": " + value for _, t in members)
            parts.append(f"{key}: {{{inner}}}")
            props[head] = {"type": "object", "properties": {
                t: {"type": "number", "description": f"unit: {units[f'{head}.{t}']}"} for _, t in members},
                "required": [t for _, t in members]}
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


def _numbers(block: np.ndarray) -> list[bytes]:
    """Every value of ``block`` (row by row) as its JSON text, by orjson (compiled): the shortest text that
    reads back as the same double (what ``float.__repr__`` gives, but for the form of some exponents:
    ``0.00001`` for ``1e-05``), ``null`` for a NaN or an infinity (as ``json.dumps`` of the reference writes
    them)."""
    import orjson

    text = orjson.dumps(np.ascontiguousarray(block, dtype=np.float64).ravel(), option=orjson.OPT_SERIALIZE_NUMPY)
    return text[1:-1].split(b",")


def _block_payloads(template: bytes, block: np.ndarray) -> list[bytes]:
    """Each row of ``block`` as its JSON payload: the values' texts (:func:`_numbers`) put into the row
    template (``%s`` per value) repeated over the block, in one ``%`` formatting, split at a separator the
    template cannot hold."""
    n = len(block)
    if n == 0 or block.shape[1] == 0:
        return [template] * n
    return (_SEP_B.join([template] * n) % tuple(_numbers(block))).split(_SEP_B)


def _reference_payloads(plan, frames, rows: np.ndarray, ns: list[int]) -> list[tuple[object, list[bytes]]]:
    """Every channel's payloads of a block, row by row (the reference the block formatting is tested against
    on every shipped scenario: ``writer="mcap"``)."""
    per_channel = []
    for log, cols, names, template, _btemplate in plan:
        out = []
        for v in rows[:, cols].tolist():
            ok = all(math.isfinite(x) for x in v)
            out.append((template % tuple(v) if ok else json.dumps(_nest_values(names, v))).encode())
        per_channel.append((log, out))
    if frames is not None:
        log, cols, nb, template, _btemplate = frames
        out = []
        for t, v in zip(ns, rows[:, cols].tolist(), strict=True):
            sec, nsec = divmod(t, 1_000_000_000)
            vals = []
            for b in range(nb):
                vals += [sec, nsec, *v[7 * b:7 * b + 7]]
            out.append((template % tuple(vals)).encode())
        per_channel.append((log, out))
    return per_channel


_SEP_B = b"\x1e"  # ASCII record separator: json.dumps escapes it inside strings, numbers never hold it


class _FoxgloveWriter:
    """Foxglove's compiled MCAP writer (``foxglove-sdk``: Rust underneath), in an SDK context of its own (the
    channels of two runs in one process never mix). ``flush`` finishes the open chunk and writes it through to
    the operating system (``MCAPWriter.flush``), which keeps the kill -9 guarantee of the module docstring.
    ``server``: a live view (:class:`mjfriction.sinks.live.LiveView`) on the same context, which receives
    the same channels and messages; with ``path`` None only the live view gets them."""

    def __init__(self, path: Path | None, chunk_size: int, server=None):
        import foxglove
        from foxglove.mcap import MCAPWriteOptions

        self._foxglove = foxglove
        self.context = server.context if server is not None else foxglove.Context()
        self._w = None
        if path is not None:
            # one compression thread: a sweep's workers each own a core; the bytes do not depend on it
            opts = MCAPWriteOptions(profile="", chunk_size=chunk_size, compression_threads=0)
            self._w = foxglove.open_mcap(path, allow_overwrite=True, context=self.context, writer_options=opts)
        self._channels = []

    def metadata(self, name: str, data: dict[str, str]) -> None:
        if self._w is not None:
            self._w.write_metadata(name, data)

    def attachment(self, name: str, media_type: str, data: bytes) -> None:
        if self._w is not None:
            self._w.attach(log_time=0, create_time=0, name=name, media_type=media_type, data=data)

    def channel(self, topic: str, schema_name: str, schema: bytes, metadata: dict[str, str] | None):
        ch = self._foxglove.Channel(topic, message_encoding="json", context=self.context,
                                    schema=self._foxglove.Schema(name=schema_name, encoding="jsonschema", data=schema),
                                    metadata=metadata)
        self._channels.append(ch)
        return ch.base.log  # the compiled channel's log(data, log_time, sink_id): no Python wrapper per message

    def flush(self) -> None:
        if self._w is not None:
            self._w.flush()

    def close(self) -> None:
        from foxglove import channel as _channel_module

        try:
            if self._w is not None:
                self._w.close()
        finally:
            for ch in self._channels:
                ch.close()
                getattr(_channel_module, "_channels_by_id", {}).pop(ch.id(), None)  # the SDK keeps every channel


class _McapPyWriter:
    """The ``mcap`` package's pure-Python writer: the independent reference the tests compare the compiled
    writer with (``writer="mcap"``), and what a run writes where ``foxglove-sdk`` is not installed."""

    def __init__(self, path: Path, chunk_size: int):
        from mcap.writer import CompressionType, Writer

        self._f = open(path, "wb")
        self._w = Writer(self._f, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._w.start(profile="", library="mjfriction")

    def metadata(self, name: str, data: dict[str, str]) -> None:
        self._w.add_metadata(name, data)

    def attachment(self, name: str, media_type: str, data: bytes) -> None:
        self._w.add_attachment(create_time=0, log_time=0, name=name, media_type=media_type, data=data)

    def channel(self, topic: str, schema_name: str, schema: bytes, metadata: dict[str, str] | None):
        sid = self._w.register_schema(name=schema_name, encoding="jsonschema", data=schema)
        cid = self._w.register_channel(topic=topic, message_encoding="json", schema_id=sid, metadata=metadata or {})
        add = self._w.add_message
        return lambda data, t, _sink=None: add(cid, log_time=t, data=data, publish_time=t)

    def flush(self) -> None:
        self._w.flush()  # closes the chunk, writes it and its message indexes, flushes the stream
        self._f.flush()

    def close(self) -> None:
        try:
            self._w.finish()
        finally:
            self._f.close()


WRITERS = ("foxglove", "mcap")
"""``McapSink``'s writers: Foxglove's compiled SDK (the default) and the ``mcap`` package's (the reference)."""


def default_writer() -> str:
    """``"foxglove"`` where ``foxglove-sdk`` imports, else ``"mcap"``."""
    try:
        import foxglove  # noqa: F401
    except ImportError:
        return "mcap"
    return "foxglove"


class McapSink:
    """Live MCAP writer (see the module docstring). ``writer``: ``"foxglove"`` (Foxglove's compiled SDK, the
    default where installed) or ``"mcap"`` (the ``mcap`` package's pure-Python writer); both write the same
    topics, log times, schemas, payloads, metadata and attachments. ``server``: a live view the same channels
    go to (:mod:`mjfriction.sinks.live`; Foxglove writer only); ``path=None`` with a server: the live view
    alone."""

    def __init__(self, path: str | Path | None, *, flush_every: int = 100, chunk_size: int = 1 << 26,
                 attachments: list[tuple[str, str, bytes]] = (), writer: str | None = None, server=None):
        if flush_every < 1:
            raise ValueError("flush_every must be at least one sample")
        writer = writer or default_writer()
        if writer not in WRITERS:
            raise ValueError(f"writer must be one of {WRITERS}, got {writer!r}")
        if server is not None and writer != "foxglove":
            raise ValueError("a live view needs the foxglove writer (pip install foxglove-sdk)")
        if path is None and server is None:
            raise ValueError("McapSink needs a path, a live view or both")
        self.path = Path(path) if path is not None else None
        self.writer = writer
        # chunk_size (64 MiB) only bounds a chunk of very wide blocks; chunks end at a block's end (a sample boundary)
        self._w = (_FoxgloveWriter(self.path, chunk_size, server) if writer == "foxglove"
                   else _McapPyWriter(self.path, chunk_size))
        self._plan: list[tuple[object, list[int], list[str], str, bytes]] = []
        self.flush_every = flush_every
        self._server = server
        self._unflushed = 0  # samples logged since the chunk last closed
        self._attachments = list(attachments)
        self._frames: tuple | None = None
        self._closed = False

    def open(self, units: dict[str, dict[str, str]], columns: dict[str, list[int]],
             metadata: dict[str, dict[str, str]] | None = None) -> None:
        """Write the ``metadata`` records and the attachments, register one channel per group;
        ``columns[topic]`` are its columns in the recorder's rows."""
        for name, data in (metadata or {}).items():
            self._w.metadata(name, data)
        for name, media_type, data in self._attachments:
            self._w.attachment(name, media_type, data)
        for topic, u in units.items():
            names = list(u)
            order, template, props = _nested(u)
            schema = {"type": "object", "title": topic, "properties": props, "required": list(props)}
            log = self._w.channel(topic, topic, json.dumps(schema).encode(),
                                  {"units": json.dumps(u, ensure_ascii=False)})
            self._plan.append((log, [columns[topic][i] for i in order], [names[i] for i in order], template,
                               _nested(u, "%s")[1].encode()))
            if topic == "/pose":
                self._add_frames(names, columns[topic])
        self._w.flush()

    def _add_frames(self, names: list[str], cols: list[int]) -> None:
        """The ``/tf`` channel of ``foxglove.FrameTransforms`` from the ``/pose`` columns."""
        bodies = list(dict.fromkeys(n.split(".", 1)[0] for n in names if "." in n))
        idx = {n: c for n, c in zip(names, cols, strict=True)}
        if not all(f"{b}.{f}" in idx for b in bodies for f in ("x", "y", "z", "qw", "qx", "qy", "qz")):
            return
        log = self._w.channel("/tf", "foxglove.FrameTransforms", json.dumps(FRAME_TRANSFORMS_SCHEMA).encode(), None)
        one = ('{"timestamp": {"sec": %d, "nsec": %d}, "parent_frame_id": "world", "child_frame_id": ' + "{body}"
               ', "translation": {"x": %r, "y": %r, "z": %r}, "rotation": {"x": %r, "y": %r, "z": %r, "w": %r}}')
        parts = [one.replace("{body}", json.dumps(b).replace("%", "%%")) for b in bodies]
        cols_tf = [idx[f"{b}.{f}"] for b in bodies for f in ("x", "y", "z", "qx", "qy", "qz", "qw")]
        template = '{"transforms": [' + ", ".join(parts) + "]}"
        self._frames = (log, cols_tf, len(bodies), template, template.replace("%r", "%s").encode())

    def write_block(self, rows: np.ndarray) -> None:
        """Write samples ``rows`` (recorder rows, column 0 the time); close the chunk at their end once
        ``flush_every`` samples are in it (every block, but for a live view's smaller ones)."""
        ns = np.rint(rows[:, 0] * 1e9).astype(np.int64).tolist()
        if self.writer == "mcap":  # the reference: formatted row by row, as a per-sample writer would
            per_channel = _reference_payloads(self._plan, self._frames, rows, ns)
        else:
            per_channel = [(log, _block_payloads(btemplate, rows[:, cols]))
                           for log, cols, _names, _template, btemplate in self._plan]
        if self._frames is not None and self.writer != "mcap":  # per body: the stamp (sec, nsec) and its pose
            log, cols, nb, _template, btemplate = self._frames
            n = len(rows)
            vals = np.empty((n, nb, 9), dtype=object)
            vals[:, :, 0] = np.array([t // 1_000_000_000 for t in ns], dtype=object)[:, None]
            vals[:, :, 1] = np.array([t % 1_000_000_000 for t in ns], dtype=object)[:, None]
            vals[:, :, 2:] = np.array(_numbers(rows[:, cols]), dtype=object).reshape(n, nb, 7)
            per_channel.append((log, (_SEP_B.join([btemplate] * n) % tuple(vals.ravel().tolist())).split(_SEP_B)))
        if self._server is not None:
            self._server.pace(float(rows[-1, 0]))
        logs = [log for log, _ in per_channel]
        for t, msgs in zip(ns, zip(*(p for _, p in per_channel), strict=True), strict=True):
            for log, m in zip(logs, msgs, strict=True):  # sample by sample, every channel, as a per-sample
                log(m, t, None)                            # writer would order them
        self._unflushed += len(rows)
        if self._unflushed >= self.flush_every:  # hand-overs of a live view are smaller: close every flush_every
            self._w.flush()
            self._unflushed = 0

    def finish(self, run: dict[str, str] | None = None) -> None:
        """Write the ``"run"`` record (status, message, wall time), the summary section and the footer."""
        if not self._closed:
            self._closed = True
            try:
                if run is not None:
                    self._w.metadata("run", run)
            finally:
                self._w.close()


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


class IncompleteRunWarning(UserWarning):
    """A run's MCAP read back with less than the run logged (a truncated or damaged file)."""


def _say_incomplete(path: Path, rows: dict, metadata: dict) -> None:
    """Warn that ``path`` gave less than its run logged, and mark the status lost where it was."""
    import warnings

    stats = mcap_statistics(path)
    state = rows.get("/state/true", next(iter(rows.values()), []))
    logged = (stats or {}).get("messages", {}).get("/state/true")
    of = f" of the {logged} it logged" if logged else " (its end is lost: the file has no summary)"
    status = metadata.get("run", {}).get("status")
    if not status:
        metadata.setdefault("run", {})["status"] = "incomplete"
    warnings.warn(f"{path}: a truncated or damaged MCAP: {len(state)} samples read{of}; the run's status "
                  f"{status or 'was not recorded (incomplete)'}", IncompleteRunWarning, stacklevel=3)


def read_mcap(path: str | Path) -> RunData:
    """Read a run's MCAP back into :class:`RunData`. A truncated or damaged file gives what could be read, with
    an :class:`IncompleteRunWarning` saying how much (against the file's own counts where its summary
    survives) and the run's status ``"incomplete"`` where it was lost; a file with nothing of a run in it
    (empty, not MCAP, the magic alone) is refused: a ConfigError naming it."""
    path = Path(path)
    rows: dict[str, list[dict]] = {}
    units: dict[str, dict[str, str]] = {}
    metadata: dict[str, dict[str, str]] = {}
    damaged = False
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
        rows, units, metadata, damaged = {}, {}, {}, True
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
    if not rows and not metadata:
        raise ConfigError("", "an MCAP file a run wrote (nothing of a run could be read: empty, damaged at its start "
                          "or not MCAP)", file=str(path))
    if damaged:
        _say_incomplete(path, rows, metadata)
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
