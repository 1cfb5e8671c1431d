"""``mjfriction docs``: every generated file of a checkout rewritten from the code by one writer, or with
``--check`` the stale ones named (exit 1).

What it writes:

* the docs pages' generated sections, one marker syntax: ``<!-- generated: KEY -->`` ... ``<!-- /generated -->``,
  ``KEY`` one of :func:`sections` (the scenario schema, the plants' contracts, the metrics, the friction
  laws, the Gymnasium ids) or ``report NAME/FILE.md``: a reproduction's tables, quoted from a full report
  folder (``--report DIR``; ``mjfriction report --update-docs`` passes its own);
* with ``--report DIR``, the docs' figures that a reproduction draws: ``docs/<paper>_<figure>.png`` is the
  report's ``<paper>-report/<figure>.png`` (:func:`report_figures`);
* every plugin package's index of what it registers (:func:`mjfriction.registry.index_text`);
* the engine plugin's parameter tables, ``engine/generated/params.h``
  (:func:`mjfriction.export.plugin_tables.header_text`).

``tests/system/test_generated.py`` runs the check: a file that does not match its generator fails there.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable
from pathlib import Path

from .. import registry
from ..errors import ConfigError
from ..paths import repo_docs_dir

__all__ = ["MARKER", "sections", "generated_files", "regenerate", "docs_section", "report_figures"]

MARKER = re.compile(r"(<!-- generated: (?P<key>[^>]+?) -->\n)(?P<body>.*?)(<!-- /generated -->)", re.S)
"""A generated section of a docs page: ``<!-- generated: KEY -->`` ... ``<!-- /generated -->``."""


def sections() -> dict[str, Callable[[], str]]:
    """The generated sections by key: what writes each (imported here, the one place that knows them all)."""
    from ..envs.gym import markdown_table
    from ..friction import law_table
    from ..reporting.schema_doc import contracts_text, metrics_text, schema_text

    return {"schema": schema_text, "contracts": contracts_text, "metrics": metrics_text, "laws": law_table,
            "gymnasium": markdown_table}


def docs_section(md_text: str) -> str:
    """What a docs page quotes of a reproduction's ``.md``: its tables (every block of ``|`` lines), as
    written, separated by a blank line."""
    blocks, cur = [], []
    for line in md_text.splitlines():
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            blocks.append("\n".join(cur))
            cur = []
    if cur:
        blocks.append("\n".join(cur))
    return "\n\n".join(blocks) + "\n"


def _page(text: str, made: dict[str, str], report: Path | None, where: str) -> str:
    def sub(m: re.Match) -> str:
        key = m.group("key").strip()
        if key.startswith("report "):
            src = report / key.split(" ", 1)[1] if report is not None else None
            body = docs_section(src.read_text(encoding="utf-8")) if src is not None and src.is_file() else None
        elif key in made:
            body = made[key]
        else:
            raise ValueError(f"{where}: a generated section of an unknown key {key!r}; the keys: "
                             f"{', '.join(made)}, report NAME/FILE.md")
        return m.group(1) + body + m.group(4) if body is not None else m.group(0)
    return MARKER.sub(sub, text)


def report_figures(docs_dir: Path, report: Path) -> dict[Path, Path]:
    """The docs' figures a reproduction of ``report`` draws: ``docs/<paper>_<figure>.png`` -> the report's
    ``<paper>-report/<figure>.png`` (the figures of sweeps and scenarios are made by their own commands)."""
    out = {}
    for png in sorted(docs_dir.glob("*.png")):
        paper, _, figure = png.stem.partition("_")
        src = report / f"{paper}-report" / f"{figure}.png"
        if figure and src.is_file():
            out[png] = src
    return out


def generated_files(docs_dir: Path, report: Path | None = None, code: bool = True) -> dict[Path, str | bytes]:
    """Every generated file of the checkout whose ``docs/`` is ``docs_dir`` and what its generator gives now
    (the docs pages with a marked section, the plugins' indexes, ``params.h``; with ``report`` the figures of
    :func:`report_figures`, as bytes; ``code``: the files under ``src/`` too, the indexes and the header)."""
    from ..export.plugin_tables import HEADER, header_text

    made = {k: fn() for k, fn in sections().items()}
    out: dict[Path, str | bytes] = {}
    for page in sorted([*docs_dir.glob("*.md"), docs_dir.parent / "README.md"]):
        text = page.read_text(encoding="utf-8") if page.is_file() else ""
        if MARKER.search(text):
            out[page] = _page(text, made, report, str(page))
    if code:
        root = Path(registry.__file__).parent
        for plugin, module in registry._plugins().items():
            where = registry._index_file(module)
            if where.is_relative_to(root):
                out[where] = registry.index_text(plugin)
        out[HEADER] = header_text()
    if report is not None:
        out.update({png: src.read_bytes() for png, src in report_figures(docs_dir, report).items()})
    return out


def regenerate(docs_dir: Path, report: Path | None = None, check: bool = False, code: bool = True) -> list[Path]:
    """Rewrite every generated file that differs from its generator (``check``: write nothing; ``code``: the
    files under ``src/`` too, :func:`generated_files`); returns those files."""
    stale = []
    for path, made in generated_files(Path(docs_dir), report, code).items():
        data = made if isinstance(made, bytes) else made.encode("utf-8")
        if not path.is_file() or path.read_bytes() != data:
            stale.append(path)
            if not check:
                path.write_bytes(data)
    return stale


def configure_docs(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction docs``."""
    p.add_argument("--check", action="store_true", help="write nothing; name the stale files and exit 1")
    p.add_argument("--report", metavar="DIR", help="a full report folder (mjfriction report) whose tables the "
                   "pages quote (<!-- generated: report NAME/FILE.md --> sections) and whose figures they show "
                   "(docs/<paper>_<figure>.png); without it they are kept")


@registry.commands.register(
    name="docs", help="rewrite every generated docs table, plugin index and plugin header from the code",
    description="Rewrite the generated sections of the docs pages (<!-- generated: KEY --> ... <!-- /generated "
    "-->: the scenario schema, the plants' contracts, the metrics, the friction laws, the Gymnasium ids, and with "
    "--report DIR the reproductions' tables and figures), every plugin package's index.toml and the engine plugin's "
    "generated/params.h from the code; --check names the stale ones and exits 1.",
    configure=configure_docs)
def cmd_docs(args) -> int:
    """Rewrite (or check) every generated file of the checkout."""
    docs = repo_docs_dir()
    if docs is None:
        raise ConfigError("docs", "a checkout of mjfriction (its docs/ folder beside src/)")
    report = Path(args.report) if args.report else None
    if report is not None and not report.is_dir():
        raise ConfigError("--report", "a report folder (mjfriction report --out DIR)", got=str(report), has_got=True)
    stale = regenerate(docs, report, check=args.check)
    root = docs.parent
    names = ", ".join(str(p.relative_to(root) if p.is_relative_to(root) else p) for p in stale)
    if args.check:
        print(f"stale: {names} (mjfriction docs rewrites them)" if stale else "every generated file is current")
        return 1 if stale else 0
    print(f"rewrote {names}" if stale else "every generated file was current")
    return 0
