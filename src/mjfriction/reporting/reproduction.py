"""A reproduction as a list of stages with one writer.

Every reproduction (a paper's ``reproduce(out, quick, progress)``, what ``mjfriction report`` and the
``pN-report`` subcommands run) is :func:`run_stages` over its stages: each stage ``stage(ctx) -> Part``
runs what it needs, leaves what later stages read in ``ctx.results`` and returns its part of the output:
tables (written as CSV + Markdown), files it drew (figures) or wrote, figure captions, shape criteria and
entries of the summary JSON. :func:`write` writes every part the same way for every reproduction: the
tables (:func:`~mjfriction.reporting.tables.write_table`), ``captions.json``
(:func:`~mjfriction.reporting.report.write_captions`), ``checks.json``
(:func:`~mjfriction.reporting.report.write_checks`) and the summary (``<summary>.json``).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .tables import write_table

__all__ = ["Table", "Part", "Context", "run_stages", "write"]


@dataclass(frozen=True)
class Table:
    """A table of a reproduction: ``<stem>.csv`` and ``<stem>.md`` (its title, then its notes, then the rows)."""

    stem: str
    title: str
    notes: str
    header: Sequence[str]
    rows: Sequence[Sequence[Any]]


@dataclass
class Part:
    """What one stage gives. ``files``: the returned files by key, in order: a :class:`Table` to write, or the
    path of a file the stage drew or wrote itself; ``captions``: PNG file name -> caption; ``checks``:
    ``(criterion, measured, target, passed[, quick tolerance])`` rows; ``summary``: entries of the summary
    JSON."""

    files: dict[str, Table | Path] = field(default_factory=dict)
    captions: dict[str, str] = field(default_factory=dict)
    checks: list[tuple] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)


@dataclass
class Context:
    """What every stage gets: the output folder, the form (``quick``), the progress callback and the results
    earlier stages left for later ones."""

    out: Path
    quick: bool
    progress: Callable[[str], None]
    results: dict[str, Any] = field(default_factory=dict)


def run_stages(out: str | Path, stages: Sequence[Callable[[Context], Part]], *, quick: bool = False,
               progress: Callable[[str], None] = print, summary: str | None = None) -> dict[str, Path]:
    """Run ``stages`` in order into ``out`` (created) and write what they give (:func:`write`); returns the
    files by key."""
    ctx = Context(Path(out), quick, progress)
    ctx.out.mkdir(parents=True, exist_ok=True)
    return write(ctx.out, [stage(ctx) for stage in stages], summary=summary)


def write(out: Path, parts: Sequence[Part], *, summary: str | None = None) -> dict[str, Path]:
    """The one writer: each part's tables and files in order, then ``captions.json`` (where a part has
    captions), ``checks.json`` (where a part has criteria) and ``<summary>.json`` (where ``summary`` names it:
    every part's summary entries, in order)."""
    from .report import write_captions, write_checks

    files: dict[str, Path] = {}
    for part in parts:
        for key, item in part.files.items():
            files[key] = (write_table(out, item.stem, item.header, item.rows, item.title, item.notes)
                          if isinstance(item, Table) else item)
    captions = {k: v for part in parts for k, v in part.captions.items()}
    if captions:
        write_captions(out, captions)
    checks = [c for part in parts for c in part.checks]
    if checks:
        files["checks"] = write_checks(out, checks)
    if summary is not None:
        path = out / f"{summary}.json"
        path.write_text(json.dumps({k: v for part in parts for k, v in part.summary.items()}, indent=2,
                                   default=float) + "\n")
        files["json"] = path
    return files
