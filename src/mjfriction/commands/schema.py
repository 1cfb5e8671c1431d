"""``mjfriction schema``: the scenario schema, in Markdown."""

from __future__ import annotations

import argparse

from .. import registry


def configure_schema(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction schema``."""
    del p  # no arguments


@registry.commands.register(name="schema", help="print the scenario schema (Markdown)",
                  description=("Print the scenario schema."),
                  configure=configure_schema)
def cmd_schema(args) -> int:
    """Print the scenario schema (Markdown)."""
    from ..reporting.schema_doc import schema_text

    print(schema_text(), end="")
    return 0
