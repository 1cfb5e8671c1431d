"""The one registry: every kind of part in one table (:data:`KINDS`), one loader (:func:`load`), one lock,
one clash rule.

The kinds: friction ``laws``, ``plants``, ``controllers``, ``observers``, paper ``metrics``, sweep ``reports``,
CLI ``commands``, ``reproductions`` (the papers' ``mjfriction report`` entries) and servo ``actuators``
(descriptions). Shipped parts and users' parts enter the same way, by decorator: :func:`register_law`,
:func:`register_plant`, :func:`register_controller`, :func:`register_observer`, :func:`register_actuator`
(a part's module decorates its class, as a user's script does; :mod:`mjfriction.plugins` is the user-facing
name of the same functions), :func:`metrics`, :func:`report`, :func:`command` and :func:`report_command`. A
name already taken is refused, naming both owners (:func:`_refuse_taken`, the one rule).

Installed packages add parts through entry points: one part each in the groups ``mjfriction.laws``,
``mjfriction.plants``, ``mjfriction.controllers``, ``mjfriction.observers`` and ``mjfriction.actuators`` (the
:attr:`Kind.group` of each kind), or a whole package in ``mjfriction.plugins`` (:data:`PLUGIN_GROUP`) that
registers whatever it has when imported. This project's built-in subcommands are such a package
(:mod:`mjfriction.commands`, entry point ``core``), as are the five papers and the identification's
reproduction: the CLI, the runner and the sweeps use them through this registry without naming them
(``tests/unit/test_layering.py`` holds that no module outside ``mjfriction.papers`` imports a paper).

A plugin package ships an index (:data:`INDEX`, ``index.toml`` beside its ``__init__.py``) of what it
registers, generated from its registrations (``python -m mjfriction.registry``; a test holds it current), so
that it is imported only when one of its parts is asked for: a subcommand that runs, a sweep's report, a
reproduction, and its metrics when a run logged the signals they read (``needs``); a package without an
index is imported whenever its kinds are looked up. Building the CLI's parser imports no plugin but the one
whose subcommand runs; a run on the wagon imports P1's package only.

* :func:`metrics` registers a function ``fn(data, settings, windows) -> dict``, the names, units and meanings
  of the metrics it returns (they join the summary of every run that logged what it ``needs``, and sweeps
  may collect them) and the signals it reads;
* :func:`report` registers a sweep report ``fn(rows, sweep, out_dir) -> files`` under the name a sweep file
  gives as ``[sweep] report``;
* :func:`command` registers a CLI subcommand: ``configure(parser)`` adds its arguments, ``run(args) -> exit
  status`` runs it.
"""

from __future__ import annotations

import dataclasses
import functools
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
    "KINDS", "Kind", "LAWS", "PLANTS", "CONTROLLERS", "OBSERVERS", "ACTUATORS", "PLUGIN_GROUP", "INDEX",
    "load", "load_entry_points", "load_plugin", "load_plugin_file", "import_package_modules", "indexes",
    "register_law", "register_plant", "register_controller", "register_observer", "register_actuator",
    "metrics", "report", "command", "report_command", "Subcommand", "MetricFunction",
    "paper_metrics", "all_metrics", "metric_units", "reports", "report_names", "find_report",
    "commands", "find_command", "command_index", "reproductions", "index_text",
]

@dataclass(frozen=True)
class Subcommand:
    """A registered CLI subcommand."""

    name: str
    help: str
    description: str
    configure: Callable  # (argparse.ArgumentParser) -> None
    run: Callable  # (argparse.Namespace) -> int
    owner: str = ""  # the module that registered it (its plugin's)
    preload: tuple[str, ...] = ()  # modules imported while start-up signals are deferred (cli.main)


@dataclass(frozen=True)
class MetricFunction:
    """A registered metric function: its metrics ``name -> (unit, meaning)`` and the signals it reads."""

    fn: Callable  # (data, settings, windows) -> dict
    names: dict[str, tuple[str, str]]
    needs: tuple[str, ...]  # "topic:field" (or "topic"): the run is handed to it when one of them is logged

    @property
    def key(self) -> str:
        """``module.function``: its name in the registry (and the order metrics are computed in)."""
        return f"{self.fn.__module__}.{self.fn.__qualname__}"


@dataclass(frozen=True)
class Kind:
    """One kind of registered part: its entries by name, the word its messages use, the entry-point group of
    single parts of this kind (None: parts of this kind come only in plugin packages) and what registers the
    shipped ones (the package whose modules decorate them; None: the plugin packages)."""

    name: str
    what: str
    entries: dict
    group: str | None = None
    shipped: str | None = None  # what registers the shipped parts: a package to import, or "module:function"


LAWS: dict[str, type] = {}
"""``law`` -> friction law class (:class:`~mjfriction.friction.base.FrictionLaw` dataclass)."""
PLANTS: dict[str, type] = {}
"""The scenario's ``model`` -> plant class; other models run on :class:`~mjfriction.plants.mjcf.MjcfPlant`."""
CONTROLLERS: dict[str, tuple[type, type | None]] = {}
"""``controller.type`` -> (controller class, parameter dataclass)."""
OBSERVERS: dict[str, tuple[type | None, type | None]] = {"none": (None, None)}
"""``observer.type`` -> (observer class, parameter dataclass); ``"none"``: no observer."""
ACTUATORS: dict[str, Any] = {}
"""Actuator description name -> :class:`~mjfriction.actuators.description.Description` (the shipped ones,
read from their folder on first use, and those registered)."""
_METRICS: dict[str, MetricFunction] = {}  # metric function key -> its registration
_REPORTS: dict[str, Callable] = {}
_COMMANDS: dict[str, Subcommand] = {}
_REPRODUCTIONS: dict[str, tuple[str, str]] = {}

KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind("laws", "friction law", LAWS, "mjfriction.laws", "mjfriction.friction"),
    Kind("plants", "plant", PLANTS, "mjfriction.plants", "mjfriction.plants"),
    Kind("controllers", "controller", CONTROLLERS, "mjfriction.controllers", "mjfriction.controllers"),
    Kind("observers", "observer", OBSERVERS, "mjfriction.observers", "mjfriction.observers"),
    Kind("actuators", "actuator description", ACTUATORS, "mjfriction.actuators",
         "mjfriction.actuators.description:register_shipped"),
    Kind("metrics", "metric function", _METRICS),
    Kind("reports", "sweep report", _REPORTS),
    Kind("commands", "subcommand", _COMMANDS),
    Kind("reproductions", "reproduction", _REPRODUCTIONS),
)}
"""Every kind of part, by the name the index files and :func:`load` use."""

PLUGIN_GROUP = "mjfriction.plugins"
"""The entry-point group of plugin packages (each registers whatever it has when imported)."""

INDEX = "index.toml"
"""The file in a plugin package listing what it registers (generated from its registrations by
:func:`index_text`), so that the registry lists its parts without importing it."""

_lock = threading.RLock()  # the one lock: every load, by any thread (a sweep's, a live view's)
_loaded: set[str] = set()  # the sources loaded: "shipped:<package>", "group:<entry-point group>", "plugin:<name>"


def _owner(obj: Any) -> str:
    if not hasattr(obj, "__qualname__") and getattr(obj, "path", None):  # a part read from a file: the file
        return str(obj.path)
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"


def _refuse_taken(name: str, what: str, taken: Any, new: Any) -> None:
    """The one clash rule: a name taken by another part is refused, naming both (the same part registered again,
    as a module imported twice does, is harmless)."""
    if taken is not None and _owner(taken) != _owner(new):
        raise ValueError(f"the {what} name {name!r} is taken by {_owner(taken)}; {_owner(new)} needs another")


# -- the loader ------------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=1)
def _plugins() -> dict[str, str]:
    """Plugin name -> its package, by the entry-point group :data:`PLUGIN_GROUP` (sorted by name; read once per
    process: scanning the installed distributions costs about 5 ms, and every run's metrics ask)."""
    return {ep.name: ep.value.split(":")[0] for ep in
            sorted(metadata.entry_points(group=PLUGIN_GROUP), key=lambda e: e.name)}


def _index_path(module: str) -> Path | None:
    spec = importlib.util.find_spec(module)  # imports the parent packages only
    for d in (spec.submodule_search_locations or []) if spec is not None else []:
        if (Path(d) / INDEX).is_file():
            return Path(d) / INDEX
    return None


@functools.lru_cache(maxsize=1)
def indexes() -> dict[str, dict | None]:
    """Plugin name -> its parsed :data:`INDEX` (None: it ships none), read once per process without importing
    the plugins (treat it as read-only)."""
    import tomllib

    out = {}
    for plugin, module in _plugins().items():
        where = _index_path(module)
        out[plugin] = tomllib.loads(where.read_text(encoding="utf-8")) if where is not None else None
    return out


def load(*kinds: str, plugin: str | None = None, all_plugins: bool = False) -> None:
    """The one loader, once per source and process, under one lock: for ``kinds`` (names of :data:`KINDS`) the
    shipped parts, the single-part entry points and the plugin packages that may register such parts (those
    whose index lists some, and those without an index); the plugin ``plugin``; or every plugin
    (``all_plugins``). A broken entry point raises, naming itself."""
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"no registry kind {sorted(unknown)}; the kinds: {', '.join(KINDS)}")
    with _lock:
        for kind in kinds:
            shipped = KINDS[kind].shipped
            if shipped is not None and f"shipped:{shipped}" not in _loaded:
                _loaded.add(f"shipped:{shipped}")
                module, _, function = shipped.partition(":")
                imported = importlib.import_module(module)
                if function:
                    getattr(imported, function)()
            group = KINDS[kind].group
            if group is not None and f"group:{group}" not in _loaded:
                _loaded.add(f"group:{group}")
                for ep in sorted(metadata.entry_points(group=group), key=lambda e: e.name):
                    _add_entry_point(kind, ep)
        wanted = []
        if plugin is not None:
            wanted.append(plugin)
        if all_plugins or kinds:
            for name, index in indexes().items():
                if all_plugins or index is None or any(index.get(k) for k in kinds):
                    wanted.append(name)
        modules = _plugins()
        for name in wanted:
            if f"plugin:{name}" not in _loaded:
                _loaded.add(f"plugin:{name}")
                importlib.import_module(modules[name])


def _add_entry_point(kind: str, ep) -> None:
    try:
        obj = ep.load()
    except Exception as e:  # noqa: BLE001 - say which plugin failed, whatever it raised
        raise ImportError(f"mjfriction plugin {ep.name!r} ({ep.group} = {ep.value!r}) failed to load: "
                          f"{type(e).__name__}: {e}") from e
    if kind == "laws":
        register_law(obj)
    elif kind == "plants":
        register_plant(obj)
    elif kind == "controllers":
        register_controller(ep.name)(obj)
    elif kind == "observers":
        register_observer(ep.name)(obj)
    else:
        register_actuator(obj)


def load_entry_points() -> None:
    """Load the installed single parts (laws, plants, controllers, observers, actuators) and the plugin packages
    that register such parts, once per process: what a scenario's validation needs."""
    load("laws", "plants", "controllers", "observers", "actuators")


def load_plugin(plugin: str) -> None:
    """Import the plugin package named ``plugin`` in :data:`PLUGIN_GROUP` (its parts register themselves)."""
    load(plugin=plugin)


# -- metrics, reports, subcommands, reproductions --------------------------------------------------------------

def metrics(table: dict[str, tuple[str, str]], needs: tuple[str, ...] | list[str] = ()):
    """Decorator: register a metric function, its metrics ``name -> (unit, meaning)`` and the signals it reads
    (``needs``: ``"topic:field"`` or ``"topic"``; a run that logged none of them is not handed to it, and its
    plugin is not imported for it). A metric name taken by another function is refused."""
    def wrap(fn):
        entry = MetricFunction(fn, dict(table), tuple(needs))
        for other in _METRICS.values():
            clash = set(table) & set(other.names)
            if clash and other.key != entry.key:
                _refuse_taken(sorted(clash)[0], "metric", other.fn, fn)
        _METRICS[entry.key] = entry
        return fn
    return wrap


def report(name: str):
    """Decorator: register a sweep report under ``name`` (a taken name is refused)."""
    def wrap(fn):
        _refuse_taken(name, "sweep report", _REPORTS.get(name), fn)
        _REPORTS[name] = fn
        return fn
    return wrap


def command(name: str, help: str, description: str, configure: Callable, owner: str | None = None,
            preload: tuple[str, ...] = ()) -> Callable:
    """Decorator: register the run function of a CLI subcommand (``owner``: the registering module, by default
    the run function's; ``preload``: modules to import before it runs, while a start-up signal is deferred; a
    taken name is refused)."""
    def wrap(fn):
        taken = _COMMANDS.get(name)
        _refuse_taken(name, "subcommand", taken.run if taken is not None else None, fn)
        _COMMANDS[name] = Subcommand(name, help, description, configure, fn, owner or fn.__module__, tuple(preload))
        return fn
    return wrap


def report_command(name: str, help: str, description: str, module: str, quick_help: str) -> None:
    """Register ``mjfriction <name> [--quick] [--out DIR]``: ``reproduce(out, quick, progress)`` of ``module``
    (a paper's reproduction module, imported when the command runs), default folder ``runs/<name>``."""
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


def _has(data, need: str) -> bool:
    topic, _, field = need.partition(":")
    group = data.signals.get(topic)
    return group is not None and (not field or field in group)


def paper_metrics(data, settings, windows) -> dict:
    """The registered metrics a run's signals allow: each function whose ``needs`` the run logged (its plugin
    imported for it then), in the order of their names, so that the summary is the same in any process."""
    out: dict = {}
    if windows is None:
        return out
    for plugin, index in indexes().items():
        declared = index.get("metrics") if index is not None else {}
        if declared is not None and (not declared.get("needs") or any(_has(data, n) for n in declared["needs"])):
            load(plugin=plugin)  # a plugin without an index, or one whose metrics read what this run logged
    for key in sorted(_METRICS):
        entry = _METRICS[key]
        if entry.needs and not any(_has(data, n) for n in entry.needs):
            continue
        got = entry.fn(data, settings, windows)
        unknown = set(got) - set(entry.names)
        assert not unknown, f"{key} returned metrics it did not register: {unknown}"
        out.update(got)
    return out


def all_metrics() -> dict[str, tuple[str, str]]:
    """The generic metrics and the papers' (name -> (unit, meaning)), the papers' read from their indexes."""
    from .analysis.metrics import METRICS

    out = {**METRICS}
    for plugin, index in indexes().items():
        if index is None:
            load(plugin=plugin)
        for name, (unit, meaning) in (index or {}).get("metrics", {}).get("names", {}).items():
            out[name] = (unit, meaning)
    for entry in _METRICS.values():
        out.update(entry.names)
    return out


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
    """The registered sweep reports: ``name -> function(rows, sweep, out)`` (every plugin that has some loaded)."""
    load("reports")
    return dict(_REPORTS)


def report_names() -> list[str]:
    """The names of every sweep report, registered or listed in a plugin's index (none imported)."""
    names = set(_REPORTS)
    for index in indexes().values():
        if index is None:
            load("reports")
            names |= set(_REPORTS)
        else:
            names |= set(index.get("reports", {}))
    return sorted(names)


def _load_owner(kind: str, name: str) -> None:
    """Import the plugin whose index lists ``name`` among its ``kind`` (every plugin of that kind where none
    does: one without an index may register it)."""
    owner = next((p for p, index in indexes().items() if index is not None and name in index.get(kind, {})), None)
    if owner is not None:
        load(plugin=owner)
    else:
        load(kind)


def find_report(name: str) -> Callable | None:
    """The sweep report ``name``, its plugin imported for it (None: no such report)."""
    if name not in _REPORTS:
        _load_owner("reports", name)
    return _REPORTS.get(name)


def commands(load_all: bool = True) -> dict[str, Subcommand]:
    """The registered subcommands (``load_all``: of every plugin; otherwise of those imported so far)."""
    if load_all:
        load("commands")
    return dict(_COMMANDS)


def find_command(name: str) -> Subcommand:
    """The subcommand ``name``, its plugin imported for it (KeyError: no such subcommand)."""
    if name not in _COMMANDS:
        _load_owner("commands", name)
    return _COMMANDS[name]


def command_index() -> dict[str, tuple[str, str, str]]:
    """``name -> (help, description, plugin)`` of every plugin's subcommands, read from their indexes; a plugin
    without one is imported and its registered subcommands listed."""
    out: dict[str, tuple[str, str, str]] = {}
    for plugin, index in indexes().items():
        if index is None:
            before = set(_COMMANDS)
            load(plugin=plugin)
            out.update({n: (c.help, c.description, plugin) for n, c in _COMMANDS.items() if n not in before})
            continue
        for name, entry in index.get("commands", {}).items():
            out[name] = (entry["help"], entry["description"], plugin)
    return out


def reproductions() -> dict[str, tuple[str, str]]:
    """``name -> (title, module)`` of every reproduction (``mjfriction report`` runs them all), from the plugins'
    indexes (none imported)."""
    out = {}
    for plugin, index in indexes().items():
        if index is None:
            load(plugin=plugin)
        else:
            out.update({n: (e["title"], e["module"]) for n, e in index.get("reproductions", {}).items()})
    out.update(_REPRODUCTIONS)
    return dict(sorted(out.items()))


def index_text(plugin: str) -> str:
    """The :data:`INDEX` of ``plugin``: what it registers (subcommands, reports, reproductions, metrics and
    the signals they read, and the names of its laws, plants, controllers, observers and actuators), in TOML."""
    import json

    module = _plugins()[plugin]
    load(plugin=plugin)

    def mine(obj_module: str) -> bool:
        return obj_module == module or obj_module.startswith(module + ".")

    def q(v) -> str:
        return json.dumps(v, ensure_ascii=False)

    lines = [f"# What {module} registers, for the registry to list it without importing it.",
             "# Generated from the registrations: python -m mjfriction.registry (do not edit).", ""]
    for name, c in sorted(_COMMANDS.items()):
        if mine(c.owner):
            lines += [f"[commands.{q(name)}]", f"help = {q(c.help)}", f"description = {q(c.description)}", ""]
    for name, (title, where) in sorted(_REPRODUCTIONS.items()):
        if mine(where):
            lines += [f"[reproductions.{q(name)}]", f"title = {q(title)}", f"module = {q(where)}", ""]
    reps = sorted(n for n, fn in _REPORTS.items() if mine(fn.__module__))
    if reps:
        lines += ["[reports]"] + [f"{q(n)} = {q(_summary_line(_REPORTS[n]))}" for n in reps] + [""]
    fns = [e for k, e in sorted(_METRICS.items()) if mine(e.fn.__module__)]
    if fns:
        needs = sorted({n for e in fns for n in e.needs}) if all(e.needs for e in fns) else []
        lines += ["[metrics]", f"needs = {q(needs)}", "", "[metrics.names]"]
        lines += [f"{q(n)} = {q(list(v))}" for e in fns for n, v in sorted(e.names.items())] + [""]
    for kind in ("laws", "plants", "controllers", "observers", "actuators"):
        names = sorted(n for n, v in KINDS[kind].entries.items()
                       if mine(getattr(v[0] if isinstance(v, tuple) else v, "__module__", "") or ""))
        if names:
            lines += [f"[{kind}]"] + [f"{q(n)} = true" for n in names] + [""]
    return "\n".join(lines)


def _summary_line(fn: Callable) -> str:
    return ((fn.__doc__ or "").strip().splitlines() or [""])[0]


def _write_indexes() -> None:
    """Rewrite every plugin's :data:`INDEX` (``python -m mjfriction.registry``)."""
    for plugin, module in _plugins().items():
        where = Path(importlib.util.find_spec(module).submodule_search_locations[0]) / INDEX
        where.write_text(index_text(plugin), encoding="utf-8")
        print(f"wrote {where}")
    indexes.cache_clear()


# -- parts by name: laws, plants, controllers, observers, actuators (shipped and users' alike) ------------------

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


def register_actuator(description: Any) -> Any:
    """Register a servo's actuator description (a
    :class:`~mjfriction.actuators.description.Description`, or the path of its TOML file, read and checked)
    under its ``name``: ``motor``/``actuator`` and ``--actuator`` then take the name. Returns the description."""
    if isinstance(description, (str, Path)):
        description = importlib.import_module("mjfriction.actuators.description").load_description(description)
    if not _derives(type(description), "mjfriction.actuators.description", "Description"):
        raise TypeError(f"register_actuator takes a Description or the path of its file, got {description!r}")
    ACTUATORS[_check_name(description.name, ACTUATORS, "actuator description", description)] = description
    return description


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
    importlib.import_module("mjfriction.registry")._write_indexes()
