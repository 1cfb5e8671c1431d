"""One writer for every generated file (``mjfriction docs``, :mod:`mjfriction.commands.docs`): the docs pages'
generated sections (one marker syntax), the plugins' indexes and the engine plugin's ``params.h`` are what
their generators give now, and the check names a stale file.

Mutations caught: a law, metric, plant contract, scenario key or Gymnasium id changed in the code and not in
its page (each table was held by its own test, two by none); a subcommand, report or metric added without its
plugin's index; a parameter range changed in Python and not in C; a section of an unknown key; a marker of the
old syntaxes left in a page (its table would never be rewritten)."""

import re
from pathlib import Path

import pytest

from mjfriction.cli import main
from mjfriction.commands.docs import MARKER, generated_files, regenerate, sections

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def test_every_generated_file_is_current():
    stale = regenerate(DOCS, check=True)
    assert stale == [], f"stale: {stale} (run `mjfriction docs`)"


def test_each_generator_has_its_section_and_the_files_are_all_there():
    files = generated_files(DOCS)
    keys = {m.group("key") for p in files if p.suffix == ".md" for m in MARKER.finditer(p.read_text("utf-8"))}
    assert set(sections()) <= keys, set(sections()) - keys
    assert {p.name for p in files} >= {"schema.md", "plants.md", "metrics.md", "friction-laws.md", "gymnasium.md",
                                       "params.h", "index.toml", "metrics.index.toml", "registration.index.toml"}
    assert any(k.startswith("report ") for k in keys)


def test_one_marker_syntax():
    """No page keeps a marker of the old syntaxes (``<!-- schema:start -->``, ``<!-- report:... -->``,
    ``<!-- law-table: ... -->``, ``<!-- gym-table -->``)."""
    old = re.compile(r"<!-- (\w+:start|\w+:end|report:|/report|law-table|/law-table|gym-table|/gym-table)")
    assert [p.name for p in DOCS.glob("*.md") if old.search(p.read_text("utf-8"))] == []


def test_the_check_names_a_stale_file_and_the_writer_mends_it(tmp_path, capsys):
    docs = tmp_path / "docs"
    docs.mkdir()
    page = docs / "laws.md"
    page.write_text("# Laws\n<!-- generated: laws -->\nold\n<!-- /generated -->\n<!-- generated: report x/y.md -->\n"
                    "kept\n<!-- /generated -->\n", encoding="utf-8")
    files = generated_files(docs, code=False)
    assert page in files and "| `lugre` |" in files[page] and "kept" in files[page]
    assert page in regenerate(docs, check=True, code=False) and "old" in page.read_text("utf-8")
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "y.md").write_text("# y\n\n| a |\n|---|\n| 1 |\n", encoding="utf-8")
    text = generated_files(docs, report=tmp_path, code=False)[page]
    assert "| 1 |" in text and "kept" not in text
    (docs / "x_fig.png").write_bytes(b"old")
    (tmp_path / "x-report").mkdir()
    (tmp_path / "x-report" / "fig.png").write_bytes(b"new")
    stale = regenerate(docs, report=tmp_path, check=True, code=False)
    assert stale == [page, docs / "x_fig.png"]  # a reproduction's figure too
    assert (docs / "x_fig.png").read_bytes() == b"old" and regenerate(docs, report=tmp_path, code=False)
    assert (docs / "x_fig.png").read_bytes() == b"new"
    assert regenerate(docs, report=tmp_path, check=True, code=False) == []
    page.write_text("<!-- generated: lawz -->\n<!-- /generated -->\n", encoding="utf-8")
    with pytest.raises(ValueError, match="unknown key 'lawz'"):
        generated_files(docs, code=False)


def test_the_command_checks_and_says_current(capsys):
    assert main(["docs", "--check"]) == 0
    assert capsys.readouterr().out.strip() == "every generated file is current"
