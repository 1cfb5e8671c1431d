"""The results table of a sweep: one row per finished run.

``results.csv`` is the table of record. It is appended one line per run as
runs finish and flushed at once, so a sweep killed at any moment keeps every
finished run, and a restart reads it back to skip them. CSV rather than
Parquet for this file because a Parquet file is readable only once its footer
is written: a killed writer would lose the whole table, or the file would
have to be rewritten after every run. Floats are written with ``repr`` (the
shortest string that reads back to the same double), so the CSV is exact.

At the end of each invocation (finished or stopped) the table is also
written, sorted by run index, as ``results.parquet`` (when pyarrow is
installed), and aggregated over seeds per sweep point in ``summary.csv`` and
``summary.md``.
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .spec import Sweep

__all__ = ["columns", "ResultsFile", "read_results", "write_parquet", "aggregate", "write_summary", "parse_cell"]

FIXED_HEAD = ("index", "run_id")
FIXED_TAIL = ("seed", "status", "message", "run_wall_s", "log_dir")
TEXT_COLUMNS = ("run_id", "status", "message", "log_dir")
"""Columns that are always strings ('' stays ''); other cells decode with :func:`parse_cell`."""


def columns(sweep: Sweep) -> list[str]:
    """Column order: index, run_id, the axis keys, seed, status, message, run_wall_s, log_dir, the metrics."""
    return [*FIXED_HEAD, *sweep.axis_keys, *FIXED_TAIL, *sweep.info.metrics]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def parse_cell(text: str):
    """Inverse of the CSV encoding: '' -> None, true/false -> bool, int, float (exact), else the string."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _decode(cols: list[str], cells: list[str]) -> dict:
    return {c: (t if c in TEXT_COLUMNS else parse_cell(t)) for c, t in zip(cols, cells, strict=True)}


def _lines(data: bytes) -> list[list[str]]:
    """The complete lines of a results.csv's bytes as cells (a line cut by a kill is not a row)."""
    data = data[: data.rfind(b"\n") + 1]
    try:
        return list(csv.reader(io.StringIO(data.decode("utf-8"), newline="")))
    except (UnicodeDecodeError, csv.Error):
        return []


def _rows_of(lines: list[list[str]], cols: list[str], path: Path) -> list[dict]:
    if not lines or lines[0] != cols:
        raise ConfigError("--out", "an output folder of this sweep (its results.csv has other columns; "
                          "use another --out or remove it)", file=str(path))
    for n, r in enumerate(lines[1:], start=2):
        if r and len(r) != len(cols):
            raise ConfigError("--out", f"an output folder of this sweep (line {n} of its results.csv has {len(r)} "
                              f"cells, not {len(cols)}; use another --out or remove it)", file=str(path))
    return [_decode(cols, r) for r in lines[1:] if r]


def recorded_rows(path: Path, cols: list[str]) -> list[dict]:
    """The whole rows of an existing ``results.csv`` (none if it is absent), read without changing it."""
    path = Path(path)
    if not path.exists():
        return []
    return _rows_of(_lines(path.read_bytes()), cols, path)


class ResultsFile:
    """Append-only ``results.csv`` (see the module docstring)."""

    def __init__(self, path: Path, cols: list[str]):
        self.path = Path(path)
        self.cols = cols
        self.rows: list[dict] = []
        if self.path.exists():
            self._recover()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "w", newline="", encoding="utf-8") as f:
                csv.writer(f).writerow(cols)
        self._f = open(self.path, "a", newline="", encoding="utf-8")
        self._w = csv.writer(self._f)

    def _recover(self) -> None:
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):  # a line cut by a kill: drop it (that run is redone)
            with open(self.path, "r+b") as f:
                f.truncate(data.rfind(b"\n") + 1)
        self.rows = _rows_of(_lines(data), self.cols, self.path)

    def append(self, row: dict) -> None:
        """Append ``row`` to the table and flush it to disk (a sweep cut off keeps every finished row)."""
        self._w.writerow([_cell(row.get(c)) for c in self.cols])
        self._f.flush()
        os.fsync(self._f.fileno())
        self.rows.append(row)

    def close(self) -> None:
        self._f.close()


def read_results(path: str | Path) -> list[dict]:
    """The rows of a sweep's results, sorted by run index, each cell decoded (:func:`parse_cell`).

    Parameters
    ----------
    path
        A sweep's output folder (its ``results.csv``) or the ``results.csv`` itself.

    Returns
    -------
    list of dict
        One row per recorded run: ``index``, ``run_id``, the axes' keys, ``seed``, ``status``, ``message``,
        ``log_dir`` and the sweep's metrics (numbers, text, or None where a run did not report one).
    """
    p = Path(path)
    if p.is_dir():
        p = p / "results.csv"
    if not p.is_file():
        raise ConfigError("", "a sweep's output folder holding results.csv, or a results.csv", file=str(path))
    rows = _lines(p.read_bytes())
    if not rows:
        raise ConfigError("", "a sweep's results.csv (this one is empty)", file=str(p))
    head = rows[0]
    out = [_decode(head, r) for r in rows[1:] if len(r) == len(head)]
    return sorted(out, key=lambda r: r["index"])


def write_parquet(rows: list[dict], cols: list[str], path: Path) -> Path | None:
    """The rows, sorted by index, as Parquet (``None`` when pyarrow is not installed)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    rows = sorted(rows, key=lambda r: r["index"])
    arrays = {}
    for c in cols:
        vals = [r.get(c) for r in rows]
        kinds = {type(v) for v in vals if v is not None}
        if kinds <= {int, float} and float in kinds:
            vals = [None if v is None else float(v) for v in vals]
        elif len(kinds) > 1:
            vals = [None if v is None else str(v) for v in vals]
        arrays[c] = pa.array(vals)
    pq.write_table(pa.table(arrays), path)
    return path


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def aggregate(rows: list[dict], sweep: Sweep) -> list[dict]:
    """Per sweep point (axis values): runs, ok runs, and mean/std over seeds of each numeric metric.

    A categorical metric (``regime``) gives its most frequent value.
    """
    keys = sweep.axis_keys
    groups: dict[tuple, list[dict]] = {}
    for r in sorted(rows, key=lambda r: r["index"]):
        groups.setdefault(tuple(r.get(k) for k in keys), []).append(r)
    out = []
    for point, rs in groups.items():
        ok = [r for r in rs if r["status"] == "ok"]
        agg = {**dict(zip(keys, point, strict=True)), "runs": len(rs), "ok": len(ok)}
        for m in sweep.info.metrics:
            vals = [r.get(m) for r in ok if r.get(m) is not None]
            if vals and all(_is_num(v) for v in vals):
                a = np.asarray(vals, dtype=float)
                agg[f"{m}_mean"] = float(np.mean(a))
                agg[f"{m}_std"] = float(np.std(a, ddof=1)) if len(a) > 1 else 0.0
            elif vals:
                agg[m] = max(set(vals), key=vals.count)
            else:
                agg[f"{m}_mean"] = math.nan
        fails = [r for r in rs if r["status"] != "ok"]
        agg["failed"] = "; ".join(sorted({r["status"] for r in fails}))
        out.append(agg)
    return out


def _fmt(v) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return "" if v is None else str(v)


def write_summary(rows: list[dict], sweep: Sweep, out: Path) -> tuple[Path, Path]:
    """``summary.csv`` (exact) and ``summary.md`` (4 significant digits) of :func:`aggregate`."""
    agg = aggregate(rows, sweep)
    cols: list[str] = []
    for a in agg:
        cols.extend(c for c in a if c not in cols)
    csv_path, md_path = out / "summary.csv", out / "summary.md"
    with open(csv_path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for a in agg:
            w.writerow([_cell(a.get(c)) for c in cols])
    lines = [f"# {sweep.info.figure or sweep.name}", "",
             f"{len(rows)} of {len(sweep.tasks)} runs recorded; mean (and std over seeds) per sweep point.", "",
             *[f"Note: {n}." for n in sweep.notes], *([""] if sweep.notes else []),
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_fmt(a.get(c)) for c in cols) + " |" for a in agg]
    md_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return csv_path, md_path
