"""The column sidecar of a run's MCAP: ``run.npz`` beside ``run.mcap``, for a fast read-back.

The MCAP is the record (Foxglove opens it, :func:`mjfriction.sinks.mcap_sink.read_mcap` reads it on its
own). Reading it back means decoding one JSON message per channel and sample: seconds for a 100 s run.
The recorder already holds every signal as a column, so at the end of a run that wrote its MCAP these
columns are saved as they were logged, one ``.npy`` entry per signal (``<topic>|<name>``, float64, the
values the MCAP holds: a NaN or an infinity is ``null`` there, NaN here), with one JSON entry
(``__run__``): the units, the metadata records and what the MCAP must show to match it.

:func:`read_columns` uses the sidecar only where it matches its MCAP: the same file size, and in the MCAP's
summary section (its statistics) the same number of messages on every channel and the same first and last
log time. A run killed outright has no sidecar (it is written after the MCAP's footer), a file changed
since has another size or other statistics, and then the MCAP is read. The sidecar is written to a
temporary name and renamed: it is whole or absent.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np

from .record import RunData

__all__ = ["SIDECAR", "write_columns", "read_columns", "mcap_statistics"]

SIDECAR = "run.npz"
"""The sidecar's name beside ``run.mcap``."""

_KEY = "__run__"


def mcap_statistics(path: Path) -> dict | None:
    """``{"size": bytes, "messages": {topic: count}, "start": ns, "end": ns}`` of a finished MCAP, from its
    summary section alone (None where it has none: an unfinished file)."""
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
    except Exception:  # noqa: BLE001 - a truncated or foreign file: no statistics, the sidecar is not used
        return None
    if summary is None or summary.statistics is None:
        return None
    st = summary.statistics
    counts: dict[str, int] = {}
    for cid, n in st.channel_message_counts.items():
        topic = summary.channels[cid].topic
        counts[topic] = counts.get(topic, 0) + int(n)
    return {"size": Path(path).stat().st_size, "messages": counts, "start": int(st.message_start_time),
            "end": int(st.message_end_time)}


def write_columns(mcap_path: Path, data: RunData) -> Path | None:
    """Save ``data`` (the recorder's record of the run that wrote ``mcap_path``) as the sidecar beside it;
    None (and nothing written) where the MCAP has no statistics to check it against."""
    mcap_path = Path(mcap_path)
    stats = mcap_statistics(mcap_path)
    if stats is None:
        return None
    arrays = {}
    for topic, sig in data.signals.items():
        for name, v in sig.items():
            a = np.asarray(v, dtype=float)
            arrays[f"{topic}|{name}"] = np.where(np.isfinite(a), a, np.nan)  # what the MCAP's null reads back as
    info = {"units": data.units, "metadata": data.metadata, "mcap": stats,
            "order": {topic: list(sig) for topic, sig in data.signals.items()}}
    arrays[_KEY] = np.array(json.dumps(info))
    path = mcap_path.with_name(SIDECAR)
    tmp = path.with_name(f".{SIDECAR}.{os.getpid()}.tmp.npz")
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_columns(mcap_path: Path) -> RunData | None:
    """The run beside ``mcap_path`` from its sidecar, or None where there is none or it does not match the
    MCAP (module docstring)."""
    mcap_path = Path(mcap_path)
    path = mcap_path.with_name(SIDECAR)
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            info = json.loads(str(z[_KEY]))
            expect = info["mcap"]
            stats = mcap_statistics(mcap_path)
            if stats is None or stats["size"] != expect["size"] or stats["start"] != expect["start"] \
                    or stats["end"] != expect["end"]:
                return None
            n_expected = {t: c for t, c in stats["messages"].items() if t in info["order"]}
            signals = {topic: {name: z[f"{topic}|{name}"] for name in names}
                       for topic, names in info["order"].items()}
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):  # a bad sidecar: the MCAP
        return None
    if n_expected != {t: len(s["t"]) for t, s in signals.items()}:
        return None
    return RunData(signals=signals, units=info["units"], metadata=info["metadata"])
