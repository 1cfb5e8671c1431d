"""The registry of what plugins add to the generic layers: metrics, sweep reports and CLI subcommands.

A plugin is a package named in the entry-point group ``mjfriction.plugins`` (this project's own
``pyproject.toml`` names the five paper packages, ``mjfriction.papers.p0`` ... ``p4``; a lab's package
names itself the same way). It registers its parts here when imported; :func:`load` imports every
plugin once, by its entry point, so the runner, the sweeps and the CLI use paper code through this
registry without naming a paper (``tests/test_layering.py`` holds that no module outside
``mjfriction.papers`` imports it).

* :func:`metrics` registers a function ``fn(data, settings, windows) -> dict``
  and the names, units and meanings of the metrics it returns (they join the
  summary of every run, and sweeps may collect them);
* :func:`report` registers a sweep report ``fn(rows, sweep, out_dir) -> files``
  under the name a sweep file gives as ``[sweep] report``;
* :func:`command` registers a CLI subcommand: ``configure(parser)`` adds its
  arguments, ``run(args) -> exit status`` runs it.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["metrics", "report", "command", "report_command", "load", "paper_metrics", "all_metrics", "reports", "commands",
           "reproductions", "Subcommand"]

_METRICS: dict[str, tuple[str, str]] = {}
_METRIC_FNS: list[Callable] = []
_REPORTS: dict[str, Callable] = {}
_COMMANDS: dict[str, Subcommand] = {}
_REPRODUCTIONS: dict[str, tuple[str, str]] = {}
_loaded = False


@dataclass(frozen=True)
class Subcommand:
    """A registered CLI subcommand."""

    name: str
    help: str
    description: str
    configure: Callable  # (argparse.ArgumentParser) -> None
    run: Callable  # (argparse.Namespace) -> int


def metrics(table: dict[str, tuple[str, str]]):
    """Decorator: register a metric function and its metrics ``name -> (unit, meaning)``."""
    def wrap(fn):
        clash = set(table) & set(_METRICS)
        if clash:
            raise ValueError(f"metrics registered twice: {sorted(clash)}")
        _METRICS.update(table)
        _METRIC_FNS.append(fn)
        return fn
    return wrap


def report(name: str):
    """Decorator: register a sweep report under ``name``."""
    def wrap(fn):
        _REPORTS[name] = fn
        return fn
    return wrap


def command(name: str, help: str, description: str, configure: Callable) -> Callable:
    """Decorator: register the run function of a CLI subcommand."""
    def wrap(fn):
        _COMMANDS[name] = Subcommand(name, help, description, configure, fn)
        return fn
    return wrap


def report_command(name: str, help: str, description: str, module: str, quick_help: str) -> None:
    """Register ``mjfriction <name> [--quick] [--out DIR]``: ``reproduce(out, quick, progress)`` of ``module``
    (a paper's reproduction module, imported when the command runs), default folder ``runs/<name>``."""
    import sys
    from pathlib import Path

    def configure(p) -> None:
        p.add_argument("--out", help=f"output folder (default runs/{name.replace('-', '_')})")
        p.add_argument("--quick", action="store_true", help=quick_help)

    def run(args) -> int:
        reproduce = importlib.import_module(module).reproduce
        out = Path(args.out) if args.out else Path("runs") / name.replace("-", "_")
        files = reproduce(out, quick=args.quick, progress=lambda m: print(m, file=sys.stderr, flush=True))
        print("wrote " + ", ".join(str(p) for p in files.values()))
        return 0
    command(name, help, description, configure)(run)
    _REPRODUCTIONS[name] = (help, module)


PLUGIN_GROUP = "mjfriction.plugins"
"""The entry-point group of plugin packages (imported by :func:`load`)."""


def load() -> None:
    """Import every plugin package named in the entry-point group :data:`PLUGIN_GROUP` (once)."""
    global _loaded
    if _loaded:
        return
    _loaded = True
    from importlib.metadata import entry_points

    for ep in sorted(entry_points(group=PLUGIN_GROUP), key=lambda e: e.name):
        importlib.import_module(ep.value.split(":")[0])


def paper_metrics(data, settings, windows) -> dict:
    """Every registered paper metric a run's signals allow (the functions skip what they cannot compute)."""
    load()
    out: dict = {}
    if windows is None:
        return out
    for fn in _METRIC_FNS:
        got = fn(data, settings, windows)
        unknown = set(got) - set(_METRICS)
        assert not unknown, f"{fn.__module__}.{fn.__name__} returned unregistered metrics {unknown}"
        out.update(got)
    return out


def all_metrics() -> dict[str, tuple[str, str]]:
    """The generic metrics and the papers' (name -> (unit, meaning))."""
    from .analysis.metrics import METRICS
    load()
    return {**METRICS, **_METRICS}


def reports() -> dict[str, Callable]:
    load()
    return dict(_REPORTS)


def commands() -> dict[str, Subcommand]:
    load()
    return dict(_COMMANDS)


def reproductions() -> dict[str, tuple[str, str]]:
    """``name -> (title, module)`` of every registered reproduction (``mjfriction report`` runs them all)."""
    load()
    return dict(sorted(_REPRODUCTIONS.items()))
