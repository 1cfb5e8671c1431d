"""What the built-in subcommands share: the error line, the ``--plugin`` files."""

from __future__ import annotations

import sys

__all__ = ["err", "plugin_files"]


def err(msg: str) -> None:
    """Print ``mjfriction: error: msg`` on stderr."""
    print(f"mjfriction: error: {msg}", file=sys.stderr)


def plugin_files(files: list[str]) -> list[str]:
    """The ``--plugin`` files, imported here first (a bad one: one line naming it), for the scenarios to record."""
    from ..registry import load_plugin_file

    for f in files:
        load_plugin_file(f, key="--plugin", file="command line")
    return files
