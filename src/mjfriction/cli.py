"""Command-line interface: ``mjfriction COMMAND``, every command a registered subcommand.

The built-in ones (``run``, ``sweep``, ``list``, ``init``, ``replay``, ``report``, ``schema``, ``export``,
``identify``: :mod:`mjfriction.commands`) and the papers' (``p0-report`` ... ``crosscheck``) enter the same way,
as plugin packages registering with :func:`mjfriction.registry.command`; the parser lists them from the
packages' indexes and imports only the package whose command runs.

Exit status: 0 on success, 2 on bad input (the message names the file, the
key and what was expected), 1 on a failed run (diverged or interrupted; its
log is kept and the message says where).
"""

from __future__ import annotations

import argparse
import os
import sys

from .commands._common import err as _err
from .errors import ConfigError, disk_full

__all__ = ["main", "build_parser"]


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser. Every subcommand is listed from its package's index (name, help, description) without
    importing the package; the one ``argv`` names is loaded and configured."""
    from . import __version__, registry

    p = argparse.ArgumentParser(
        prog="mjfriction", description="MuJoCo friction testbed: run scenarios and sweeps, list and replay them."
    )
    p.add_argument("--version", action="version", version=f"mjfriction {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    argv = sys.argv[1:] if argv is None else argv
    wanted = next((a for a in argv if not a.startswith("-")), None)  # the top level takes no option values
    for name, (help_, description, _plugin) in registry.command_index().items():
        sp = sub.add_parser(name, help=help_, description=description)
        if name == wanted:  # the one that runs: its package is imported, its arguments added
            cmd = registry.find_command(name)
            cmd.configure(sp)
            sp.set_defaults(func=cmd.run, preload=cmd.preload)
    return p


def main(argv: list[str] | None = None) -> int:
    """The ``mjfriction`` command line: parse ``argv`` (default: the process's), run the subcommand, return its exit
    status (2 and one line for a bad input; 1 and one line when interrupted by SIGINT or SIGTERM)."""
    import importlib

    from .run.stopping import StopFlag, signals_raise

    # Start-up is covered too. While the parser is built (the paper packages' subcommands load here) and
    # the command's heavy modules (MuJoCo, NumPy) are imported, a signal only sets a flag, read once they
    # are in: a signal inside a C extension's import would otherwise surface as any exception at all.
    # Afterwards SIGINT and SIGTERM raise until a run's or sweep's own stop flag takes over.
    try:
        with StopFlag() as startup:
            parser = build_parser(argv)
            args = parser.parse_args(argv)
            for module in getattr(args, "preload", ()):
                try:
                    importlib.import_module(module)
                except ImportError:  # an optional part: the command runs without it
                    pass
        if startup:
            raise KeyboardInterrupt(startup.signal_name)
        with signals_raise():
            code = args.func(args)
            sys.stdout.flush()  # a closed pipe shows here, inside the handler below, not at interpreter exit
            return code
    except ConfigError as e:
        _err(str(e))
        return 2
    except BrokenPipeError:  # `mjfriction list | head`: the reader left; say nothing more (Python docs' recipe)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except Exception as e:  # a signal inside a C extension's import surfaces as its ImportError, caused by it
        full = disk_full(e)
        if full is not None:  # a full disk or quota: one line, whatever was writing
            _err(f"{full.filename or 'a file'}: no space left to write it ({full.strerror}); free some and run the "
                 "same command again")
            return 1
        name = _interrupting_signal(e)
        if name is None:
            raise
        _err(f"interrupted by {name}")
        return 1
    except KeyboardInterrupt as e:
        _err(f"interrupted by {_interrupting_signal(e)}")
        return 1


def _interrupting_signal(e: BaseException) -> str | None:
    """The signal that raised ``e`` or one of its causes ("SIGINT", "SIGTERM"), or None."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return getattr(e, "signal_name", None) or (e.args[0] if e.args else "SIGINT")
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return None


if __name__ == "__main__":
    sys.exit(main())
