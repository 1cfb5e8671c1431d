"""``mjfriction list`` and ``mjfriction init``: the shipped scenarios and sweeps, and copies of them to edit."""

from __future__ import annotations

import argparse
import os
import tomllib
from pathlib import Path

from .. import registry
from ..errors import ConfigError


def _group_of(name: str) -> str:
    """The group of a shipped file: its name's prefix before the first ``_`` when that is a letter and digits
    (the shipped files' convention, one prefix per source), upper-cased; ``other`` for the rest."""
    head = name.split("_", 1)[0]
    return head.upper() if "_" in name and len(head) > 1 and head[0].isalpha() and head[1:].isdigit() else "other"


def configure_list(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction list``."""
    p.add_argument("--dir", help="folder to list (default: the shipped scenarios)")


@registry.commands.register(name="list", help="list the shipped scenarios and sweeps",
                  description=("List the scenarios and the sweeps, grouped by paper, with their one-line "
                               "descriptions; run one by its name."),
                  configure=configure_list)
def cmd_list(args) -> int:
    """List the shipped scenarios and sweeps (or --dir's), grouped by paper."""
    from ..paths import scenarios_dir

    folder = Path(args.dir) if args.dir else scenarios_dir()
    if not folder.is_dir():
        raise ConfigError("--dir", "an existing folder of scenario and sweep files", got=str(folder), has_got=True)
    print("Scenarios (mjfriction run NAME):", flush=True)  # before the files are read: a reader sees it at once
    groups: dict[str, dict[str, list[str]]] = {"Scenarios": {}, "Sweeps": {}}
    for p in sorted(folder.glob("*.toml")):
        kind = "Scenarios"
        try:
            raw = tomllib.loads(p.read_text(encoding="utf-8"))
            kind = "Sweeps" if "sweep" in raw and "scenario" not in raw else "Scenarios"
            table = raw.get("scenario") or raw.get("sweep") or {}
            desc = str(table.get("description", "")) if isinstance(table, dict) else ""
        except tomllib.TOMLDecodeError as e:
            desc = f"(invalid TOML: {e})"
        except (UnicodeDecodeError, OSError) as e:
            desc = f"(unreadable: {'not a UTF-8 text file' if isinstance(e, UnicodeDecodeError) else e.strerror})"
        groups[kind].setdefault(_group_of(p.stem), []).append(f"  {p.stem:30s} {desc}")
    for kind, papers in groups.items():
        if kind == "Sweeps":
            print("Sweeps (mjfriction sweep NAME):")
        if not papers:
            print("  (none)")
        for paper in sorted(papers, key=lambda k: (k == "other", k)):
            print(f" {paper}")
            for line in papers[paper]:
                print(line)
    return 0


def configure_init(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction init``."""
    p.add_argument("name", metavar="NAME", help="a shipped scenario or sweep (mjfriction list)")
    p.add_argument("dest", metavar="DEST", nargs="?", help="where to write it (default ./NAME.toml)")


@registry.commands.register(name="init", help="copy a shipped scenario or sweep out to edit",
                  description=("Copy the shipped scenario or sweep NAME to DEST (a file, or a folder to put "
                               "NAME.toml in; default ./NAME.toml); a sweep's base scenario comes along. Never "
                               "overwrites."),
                  configure=configure_init)
def cmd_init(args) -> int:
    """Copy a shipped scenario or sweep (with its base scenario) to DEST; never overwrites."""
    import shutil

    from ..paths import shipped

    src = shipped(args.name)
    if src is None:
        raise ConfigError("NAME", "the name of a shipped scenario or sweep (mjfriction list)", got=args.name,
                          has_got=True)
    text = args.dest or "."
    # a folder: one that exists, a trailing slash, or a name that is no .toml file (created, parents too)
    folder = text.endswith(("/", os.sep)) or Path(text).is_dir() or Path(text).suffix != ".toml"
    dest = Path(text) / src.name if folder else Path(text)
    if folder and Path(text).exists() and not Path(text).is_dir():
        raise ConfigError("DEST", "a folder (or a .toml file name)", got=text, has_got=True)
    if dest.exists():
        raise ConfigError("DEST", "a file that does not exist yet (init never overwrites)", got=str(dest),
                          has_got=True)
    if not folder and not dest.parent.is_dir():
        raise ConfigError("DEST", "a .toml file in an existing folder (or a folder to create)", got=str(dest),
                          has_got=True)
    copies = [(src, dest)]
    raw = tomllib.loads(src.read_text(encoding="utf-8"))
    base = (raw.get("sweep") or {}).get("scenario") if "scenario" not in raw else None
    if base:  # a sweep names its base scenario relative to itself: copy it beside, unless one is there
        b = src.parent / base
        if b.is_file() and not (dest.parent / base).exists():
            copies.append((b, dest.parent / base))
    if folder:
        try:
            dest.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ConfigError("DEST", f"a folder that can be created ({e.strerror})", got=text, has_got=True) from None
    for a, b in copies:
        shutil.copyfile(a, b)
        print(f"wrote {b} (from {a.name})")
    return 0
