"""MCAP log of a run: one JSON channel per signal group, written while the run proceeds.

* Messages are JSON objects ``{"t": ..., "<signal>": ...}`` stamped with the
  simulation time (``log_time = publish_time = t`` in ns) on channels with a
  JSON schema; channel metadata carry the units (``"units"``: JSON object).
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
from mcap.stream_reader import StreamReader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer

from .recorder import RunData

__all__ = ["McapSink", "read_mcap"]


class McapSink:
    """Live MCAP writer (see the module docstring)."""

    def __init__(self, path: str | Path, metadata: dict[str, dict[str, str]], *, flush_every: int = 100,
                 chunk_size: int = 1 << 26):
        if flush_every < 1:
            raise ValueError("flush_every must be at least one sample")
        self.path = Path(path)
        self._f = open(self.path, "wb")
        # chunk_size (64 MiB) only bounds a chunk of very wide blocks; chunks end at a block's end (a sample boundary)
        self._w = Writer(self._f, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._w.start(profile="", library="mjfriction")
        self._metadata = metadata
        self._plan: list[tuple[int, list[int], list[str], str]] = []
        self.flush_every = flush_every
        self._closed = False

    def open(self, units: dict[str, dict[str, str]], columns: dict[str, list[int]]) -> None:
        """Register one channel per group; ``columns[topic]`` are its columns in the recorder's rows."""
        for name, data in self._metadata.items():
            self._w.add_metadata(name, data)
        for topic, u in units.items():
            schema = {"type": "object", "title": topic,
                      "properties": {n: {"type": "number", "description": f"unit: {unit}"} for n, unit in u.items()}}
            sid = self._w.register_schema(name=topic, encoding="jsonschema", data=json.dumps(schema).encode())
            cid = self._w.register_channel(
                topic=topic, message_encoding="json", schema_id=sid,
                metadata={"units": json.dumps(u, ensure_ascii=False)})
            names = list(u)
            template = "{" + ", ".join(json.dumps(n).replace("%", "%%") + ": %r" for n in names) + "}"
            self._plan.append((cid, columns[topic], names, template))
        self._f.flush()

    def write_block(self, rows: np.ndarray) -> None:
        """Write samples ``rows`` (recorder rows, column 0 the time) and close the chunk at their end."""
        ns = np.rint(rows[:, 0] * 1e9).astype(np.int64).tolist()
        per_channel = []
        for cid, cols, names, template in self._plan:
            block = rows[:, cols]
            finite = np.isfinite(block).all(axis=1).tolist()
            payloads = [(template % tuple(v) if ok else
                         json.dumps({n: (x if math.isfinite(x) else None) for n, x in zip(names, v)})).encode()
                        for v, ok in zip(block.tolist(), finite)]
            per_channel.append((cid, payloads))
        add = self._w.add_message
        for i, t in enumerate(ns):  # sample by sample, every channel: the order a per-sample writer gives
            for cid, payloads in per_channel:
                add(cid, log_time=t, data=payloads[i], publish_time=t)
        self._w.flush()  # closes the chunk, writes it and its message indexes, flushes the stream

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._w.add_metadata(name, data)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._w.finish()
            self._f.close()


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
                units.setdefault(channel.topic, json.loads(channel.metadata.get("units", "{}")))
                rows.setdefault(channel.topic, []).append(json.loads(message.data))
            for md in reader.iter_metadata():
                metadata[md.name] = dict(md.metadata)
    except Exception:  # truncated file: stream the complete records
        rows, units, metadata = {}, {}, {}
        channels: dict[int, Channel] = {}
        with open(path, "rb") as f:
            try:
                for rec in StreamReader(f, skip_magic=False).records:
                    if isinstance(rec, Channel):
                        channels[rec.id] = rec
                        units.setdefault(rec.topic, json.loads(rec.metadata.get("units", "{}")))
                    elif isinstance(rec, Message) and rec.channel_id in channels:
                        rows.setdefault(channels[rec.channel_id].topic, []).append(json.loads(rec.data))
                    elif isinstance(rec, Metadata):
                        metadata[rec.name] = dict(rec.metadata)
                    elif isinstance(rec, Schema):
                        pass
            except Exception:
                pass  # the incomplete tail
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
        signals[topic] = {n: np.array([np.nan if m.get(n) is None else m.get(n) for m in msgs], dtype=float) for n in names}
    return RunData(signals=signals, units=units, metadata=metadata)
