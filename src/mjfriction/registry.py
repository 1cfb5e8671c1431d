"""The one registry: friction laws, plants, controllers, observers, metrics, sweep reports, CLI subcommands.

Shipped parts and users' parts enter the same way, by decorator: :func:`register_law`,
:func:`register_plant`, :func:`register_controller`, :func:`register_observer` (a law's module decorates its
class, as a user's script does; :mod:`mjfriction.plugins` is the user-facing name of the same functions),
:func:`metrics`, :func:`report`, :func:`command` and :func:`report_command`. A name already taken is
refused. Installed packages add parts through entry points: the groups ``mjfriction.laws``,
``mjfriction.controllers``, ``mjfriction.observers`` (one class each, :func:`load_entry_points`) and
``mjfriction.plugins`` (a package that registers whatever it has when imported, :func:`load`).

A plugin is a package named in the entry-point group ``mjfriction.plugins`` (this project's own
``pyproject.toml`` names the five paper packages, ``mjfriction.papers.p0`` ... ``p4``; a lab's package
names itself the same way). It registers its parts here when imported; :func:`load` imports every
plugin once, by its entry point, so the runner, the sweeps and the CLI use paper code through this
registry without naming a paper (``tests/unit/test_layering.py`` holds that no module outside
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

import dataclasses
import hashlib
import importlib
import importlib.util
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = [
    "LAWS",
    "PLANTS",
    "CONTROLLERS",
    "OBSERVERS",
    "import_package_modules",
    "register_law",
    "register_plant",
    "register_controller",
    "register_observer",
    "load_entry_points",
    "load_plugin_file",
    "metric_units",
    "GROUPS",
    "metrics",
    "report",
    "command",
    "report_command",
    "load",
    "paper_metrics",
    "all_metrics",
    "reports",
    "commands",
    "reproductions",
    "Subcommand",
    "COMMAND_INDEX",
    "command_index",
    "command_index_text",
    "load_plugin",
]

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
    owner: str = ""  # the module that registered it (its plugin's)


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


def _owner(obj: Any) -> str:
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"


def _refuse_taken(name: str, what: str, taken: Any, new: Any) -> None:
    """The one clash rule: a name taken by another part is refused, naming both (the same part registered again,
    as a module imported twice does, is harmless)."""
    if taken is not None and _owner(taken) != _owner(new):
        raise ValueError(f"the {what} name {name!r} is taken by {_owner(taken)}; {_owner(new)} needs another")


def report(name: str):
    """Decorator: register a sweep report under ``name`` (a taken name is refused)."""
    def wrap(fn):
        _refuse_taken(name, "sweep report", _REPORTS.get(name), fn)
        _REPORTS[name] = fn
        return fn
    return wrap


def command(name: str, help: str, description: str, configure: Callable, owner: str | None = None) -> Callable:
    """Decorator: register the run function of a CLI subcommand (``owner``: the registering module, by default
    the run function's; a taken name is refused)."""
    def wrap(fn):
        taken = _COMMANDS.get(name)
        _refuse_taken(name, "subcommand", taken.run if taken is not None else None, fn)
        _COMMANDS[name] = Subcommand(name, help, description, configure, fn, owner or fn.__module__)
        return fn
    return wrap


COMMAND_INDEX = "commands.toml"
"""The file in a plugin package listing its subcommands' names, help and description (generated from its
registrations by :func:`command_index_text`; ``tests/unit/test_papers_registry.py`` holds it current), so
that the CLI lists them without importing the plugin."""


def _plugins() -> dict[str, str]:
    from importlib.metadata import entry_points

    return {ep.name: ep.value.split(":")[0] for ep in sorted(entry_points(group=PLUGIN_GROUP), key=lambda e: e.name)}


def command_index() -> dict[str, tuple[str, str, str]]:
    """``name -> (help, description, plugin)`` of every plugin's subcommands, without importing a plugin that
    ships a :data:`COMMAND_INDEX` (its package is located, not run); a plugin without one is imported and its
    registered subcommands listed."""
    import importlib.util
    import tomllib
    from pathlib import Path

    out: dict[str, tuple[str, str, str]] = {}
    for plugin, module in _plugins().items():
        spec = importlib.util.find_spec(module)  # imports the parent packages only
        where = list(spec.submodule_search_locations or []) if spec is not None else []
        index = next((Path(d) / COMMAND_INDEX for d in where if (Path(d) / COMMAND_INDEX).is_file()), None)
        if index is None:
            before = set(_COMMANDS)
            load_plugin(plugin)
            out.update({n: (c.help, c.description, plugin) for n, c in _COMMANDS.items() if n not in before})
            continue
        for name, entry in tomllib.loads(index.read_text(encoding="utf-8")).items():
            out[name] = (entry["help"], entry["description"], plugin)
    return out


def load_plugin(plugin: str) -> None:
    """Import the plugin package named ``plugin`` in :data:`PLUGIN_GROUP` (its parts register themselves)."""
    importlib.import_module(_plugins()[plugin])


def command_index_text(plugin: str) -> str:
    """The :data:`COMMAND_INDEX` of ``plugin``: its registered subcommands, in TOML."""
    import json

    module = _plugins()[plugin]
    load_plugin(plugin)
    lines = [f"# The subcommands {module} registers, for `mjfriction --help` without importing it.",
             "# Generated from the registrations: python -m mjfriction.registry (do not edit).", ""]
    for name, c in sorted(_COMMANDS.items()):
        if c.owner == module or c.owner.startswith(module + "."):
            lines += [f"[{json.dumps(name)}]", f"help = {json.dumps(c.help, ensure_ascii=False)}",
                      f"description = {json.dumps(c.description, ensure_ascii=False)}", ""]
    return "\n".join(lines)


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
    command(name, help, description, configure, owner=module)(run)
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


def _write_command_indexes() -> None:
    """Rewrite every plugin's :data:`COMMAND_INDEX` that has subcommands (``python -m mjfriction.registry``)."""
    import importlib.util
    from pathlib import Path

    for plugin, module in _plugins().items():
        text = command_index_text(plugin)
        if "\n[" in text:
            where = Path(importlib.util.find_spec(module).submodule_search_locations[0]) / COMMAND_INDEX
            where.write_text(text, encoding="utf-8")
            print(f"wrote {where}")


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


def metric_units(names, contract) -> dict[str, tuple[str, str]]:
    """Unit and meaning of each metric in ``names`` (``rms_error``, ``rms_error.elbow``, ...), the coordinate's,
    joint's or command's unit filled in from the plant's ``contract``."""
    known = all_metrics()
    coords = {c.name: c for c in contract.coordinates}
    commands = contract.command_units
    out = {}
    for m in names:
        base, _, which = m.partition(".")
        unit, doc = known.get(base, ("", ""))
        coord = coords.get(which) or (contract.coordinates[0] if len(coords) == 1 else None)
        if coord is not None and "coordinate unit" in unit:
            unit = unit.replace("coordinate unit", coord.unit)
        joint = which if which in contract.friction_joints else (
            contract.friction_joints[0] if len(contract.friction_joints) == 1 else "")
        if joint and unit.startswith("joint force unit"):
            unit = contract.joint(joint).force_unit
        command = which if which in commands else (next(iter(commands)) if len(commands) == 1 else "")
        if command and "command unit" in unit:
            unit = unit.replace("command unit", commands[command])
        out[m] = (unit, doc)
    return out


def reports() -> dict[str, Callable]:
    """The registered sweep reports: ``name -> function(rows, sweep, out)`` (every plugin loaded)."""
    load()
    return dict(_REPORTS)


def commands(load: bool = True) -> dict[str, Subcommand]:
    """The registered subcommands (``load``: of every plugin; otherwise of those imported so far)."""
    if load:
        globals()["load"]()
    return dict(_COMMANDS)


def reproductions() -> dict[str, tuple[str, str]]:
    """``name -> (title, module)`` of every registered reproduction (``mjfriction report`` runs them all)."""
    load()
    return dict(sorted(_REPRODUCTIONS.items()))


# -- parts by name: laws, plants, controllers, observers (shipped and users' alike) --------------------------

GROUPS = {"laws": "mjfriction.laws", "controllers": "mjfriction.controllers", "observers": "mjfriction.observers"}
"""The entry-point groups."""

_entry_points_loaded = False
_lock = threading.Lock()

LAWS: dict[str, type] = {}
"""``law`` -> friction law class (:class:`~mjfriction.friction.base.FrictionLaw` dataclass)."""
PLANTS: dict[str, type] = {}
"""The scenario's ``model`` -> plant class; other models run on :class:`~mjfriction.plants.mjcf.MjcfPlant`."""
CONTROLLERS: dict[str, tuple[type, type | None]] = {}
"""``controller.type`` -> (controller class, parameter dataclass)."""
OBSERVERS: dict[str, tuple[type | None, type | None]] = {"none": (None, None)}
"""``observer.type`` -> (observer class, parameter dataclass); ``"none"``: no observer."""


def _check_name(name: Any, registry: dict, what: str, obj: Any) -> str:
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"a {what} needs a name that is a Python identifier (got {name!r} for {obj!r})")
    taken = registry.get(name)
    if isinstance(taken, tuple):  # controllers and observers: (class, parameters)
        taken = taken[0]
    _refuse_taken(name, what, taken, obj)
    return name


def _derives(cls: Any, module: str, name: str) -> bool:
    """Whether ``cls`` is a class with ``module.name`` among its bases, told without importing that module
    (the registry imports no part: the parts import it, so it cannot close an import circle)."""
    return isinstance(cls, type) and any(b.__module__ == module and b.__name__ == name for b in cls.__mro__)


def import_package_modules(package: str, path) -> None:
    """Import every module of a package (its ``__name__`` and ``__path__``), so that each part a module
    defines registers itself by its decorator: adding a law, plant, controller or observer is adding its
    module, nothing else."""
    import pkgutil

    for mod in pkgutil.iter_modules(path):
        if not mod.ispkg and not mod.name.startswith("_"):
            importlib.import_module(f"{package}.{mod.name}")


def register_law(cls: type) -> type:
    """Register a :class:`~mjfriction.friction.base.FrictionLaw` subclass (a frozen dataclass whose fields are
    its parameters, declared with :func:`mjfriction.params.param`) under its ``name``; returns the class."""
    if not (_derives(cls, "mjfriction.friction.base", "FrictionLaw") and dataclasses.is_dataclass(cls)):
        raise TypeError(f"register_law takes a FrictionLaw dataclass, got {cls!r}")
    LAWS[_check_name(cls.name, LAWS, "friction law", cls)] = cls
    return cls


def _register_typed(registry: dict, what: str, name: str | None, params: type | None):
    def deco(cls: type) -> type:
        p = params if params is not None else getattr(cls, "Params", None)
        if p is not None and not dataclasses.is_dataclass(p):
            raise TypeError(f"the {what} {cls.__name__}'s parameters must be a dataclass, got {p!r}")
        key = _check_name(name or getattr(cls, "name", None), registry, what, cls)
        registry[key] = (cls, p)
        if not getattr(cls, "name", ""):  # the class knows the name it is registered under (its errors say it)
            cls.name = key
        return cls
    return deco


def register_controller(name: str | None = None, params: type | None = None):
    """Decorator: register a :class:`~mjfriction.controllers.base.Controller` subclass as ``[controller] type``.

    It is constructed as ``cls(params, constants, period, resolutions, input_delay, contract=...)``.

    Parameters
    ----------
    name
        The scenario's ``type`` (default: the class's ``name``); a taken name is refused.
    params
        Its parameter dataclass (default: the class's ``Params``), validated from the ``[controller]`` table.
    """
    return _register_typed(CONTROLLERS, "controller", name, params)


def register_observer(name: str | None = None, params: type | None = None):
    """Decorator: register an :class:`~mjfriction.observers.base.Observer` subclass as ``[observer] type``.

    It is constructed as ``cls(params, constants, period)``.

    Parameters
    ----------
    name
        The scenario's ``type`` (default: the class's ``name``); a taken name is refused.
    params
        Its parameter dataclass (default: the class's ``Params``), validated from the ``[observer]`` table.
    """
    return _register_typed(OBSERVERS, "observer", name, params)


def register_plant(cls: type) -> type:
    """Register a :class:`~mjfriction.plants.base.Plant` subclass under its ``model_name`` (the scenario's
    ``model``); returns the class."""
    if not _derives(cls, "mjfriction.plants.base", "Plant"):
        raise TypeError(f"register_plant takes a Plant subclass, got {cls!r}")
    PLANTS[_check_name(cls.model_name, PLANTS, "plant", cls)] = cls
    return cls


def load_entry_points() -> None:
    """Load the installed plugins' entry points once per process (a broken one raises, naming itself)."""
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    with _lock:
        if _entry_points_loaded:
            return
        _entry_points_loaded = True
        for kind, group in GROUPS.items():
            for ep in metadata.entry_points(group=group):
                try:
                    obj = ep.load()
                except Exception as e:  # noqa: BLE001 - say which plugin failed, whatever it raised
                    raise ImportError(f"mjfriction plugin {ep.name!r} ({group} = {ep.value!r}) failed to load: "
                                      f"{type(e).__name__}: {e}") from e
                if kind == "laws":
                    register_law(obj)
                elif kind == "controllers":
                    register_controller(ep.name)(obj)
                else:
                    register_observer(ep.name)(obj)


_plugin_files: dict[str, object] = {}


def load_plugin_file(path: str | Path, key: str = "--plugin", file: str | None = None) -> None:
    """Import the Python file ``path`` once per process (its decorators register its laws, controllers and
    observers): ``mjfriction run --plugin FILE`` and a scenario's ``[plugins] files``. A file that is missing
    or fails to import is a :class:`~mjfriction.errors.ConfigError` on ``key`` (of ``file``), one line."""
    from .errors import ConfigError

    resolved = Path(path).expanduser().resolve()
    if str(resolved) in _plugin_files:
        return
    if not resolved.is_file() or resolved.suffix != ".py":
        raise ConfigError(key, "an existing Python file (.py) of plugins", got=str(path), has_got=True, file=file)
    name = "mjfriction_plugin_" + hashlib.sha1(str(resolved).encode()).hexdigest()[:12] + "_" + \
        "".join(c if c.isalnum() else "_" for c in resolved.stem)
    spec = importlib.util.spec_from_file_location(name, resolved)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses and pickling look the module up by name
    try:
        spec.loader.exec_module(module)
    except Exception as e:  # noqa: BLE001 - one line naming the file, whatever it raised
        del sys.modules[name]
        first = (str(e).strip().splitlines() or [""])[0]
        raise ConfigError(key, f"a plugin file that imports ({resolved.name}: {type(e).__name__}: {first})",
                          got=str(path), has_got=True, file=file) from None
    _plugin_files[str(resolved)] = module


if __name__ == "__main__":  # run as a script this file is __main__, not the registry the plugins fill
    importlib.import_module("mjfriction.registry")._write_command_indexes()
