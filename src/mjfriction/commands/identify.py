"""``mjfriction identify``: friction identification from measured logs (:mod:`mjfriction.identification.cli`)."""

from __future__ import annotations

import argparse

from .. import registry


def configure_identify(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction identify`` (its own subcommands)."""
    from ..identification.cli import configure  # argparse only: light

    configure(p)


@registry.commands.register(name="identify", help="identify friction from measured logs (fit, evaluate)",
                  description=("Friction identification from measured logs of the servo-pendulum bench "
                               "(docs/identification.md): `identify fit` and `identify evaluate`."),
                  configure=configure_identify, preload=("mjfriction.identification.replay",))
def cmd_identify(args) -> int:
    """Run ``identify SUBCOMMAND`` (:mod:`mjfriction.identification.cli`)."""
    from ..identification.cli import run

    return run(args)
