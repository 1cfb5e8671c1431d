"""Result tables: CSV for programs, a Markdown rendering for people (and for ``mjfriction report``).

:func:`write_table` writes ``<stem>.csv`` (floats as Python's ``repr``, so they read back exactly) and
``<stem>.md`` (a ``# title``, the notes, then the table with floats to 4 significant digits and ``-`` for a
missing value); :func:`markdown_table` is the table alone.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

__all__ = ["markdown_table", "write_table", "md_cell"]


def md_cell(text) -> str:
    """``text`` as one cell of a Markdown pipe table: a ``|`` in it escaped (``mean |q| (rad)`` would split the
    cell in two and shift every column after it)."""
    return re.sub(r"(?<!\\)\|", r"\\|", str(text))


def _cell(c) -> str:
    if c is None or (isinstance(c, float) and math.isnan(c)):
        return "-"
    return f"{c:.4g}" if isinstance(c, float) else md_cell(c)


def markdown_table(header, rows) -> list[str]:
    """The lines of a Markdown pipe table (every ``|`` inside a cell escaped: :func:`md_cell`)."""
    return ["| " + " | ".join(md_cell(h) for h in header) + " |", "|" + "---|" * len(header)] + [
        "| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]


def write_table(out: str | Path, stem: str, header, rows, title: str, notes: str, *, nan: str = "nan") -> Path:
    """``<stem>.csv`` and ``<stem>.md`` in ``out``; a NaN is written to the CSV as ``nan`` (the text). Returns
    the Markdown file."""
    out = Path(out)
    with open(out / f"{stem}.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows([[nan if isinstance(c, float) and math.isnan(c) else c for c in r] for r in rows])
    md = out / f"{stem}.md"
    md.write_text("\n".join([f"# {title}", "", notes, "", *markdown_table(header, rows)]) + "\n")
    return md
