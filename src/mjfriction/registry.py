"""The one registry: every kind of part is a :class:`Kind` with the same three doors, ``register``, ``get`` and
``names``, one naming rule and one clash rule, one lock over every loader and cache; :data:`KINDS` lists them.

The kinds: friction ``laws``, ``plants``, ``controllers``, ``observers``, servo ``actuators`` (descriptions),
generic ``metric_families`` and the papers' ``metrics``, sweep ``reports``, CLI ``commands``, the papers'
``reproductions`` (each also a ``<name>`` subcommand) and ``gym_ids`` (the shipped scenarios as Gymnasium ids).

One way in for every part, shipped or a user's: ``KIND.register(part, **info)`` registers ``part`` and returns
it; ``KIND.register(**info)`` is the decorator that does the same, so ``@laws.register`` on a class, or
``@controllers.register(params=MyParams)``, or ``actuators.register("my_servo.toml")``. :mod:`mjfriction.plugins`
is the user-facing name of the kinds. A name is a letter followed by letters, digits, ``_`` and ``-``
(:data:`NAME_RULE`); a name already taken by another part (an alias included) is refused, naming both owners.

Parts arrive from plugin packages, found by the entry-point group ``mjfriction.plugins`` (:data:`PLUGIN_GROUP`):
the shipped laws, plants, controllers, observers, actuators and metric families are such packages of this
distribution, as are the built-in subcommands (``core``), the five papers and the identification's
reproduction, and a user's package is one the same way; single parts come by the groups ``mjfriction.laws``,
``.plants``, ``.controllers``, ``.observers`` and ``.actuators`` (the :attr:`Kind.group`), and a Python file by
:func:`load_plugin_file` (``--plugin FILE``, ``[plugins] files``). Each plugin package ships an index
(:data:`INDEX`, ``index.toml`` beside its ``__init__.py``) of what it registers, generated from its
registrations (``mjfriction docs``; a test holds it current), so that a package is imported only when one of its
parts is asked for; a package without an index is imported whenever its kinds are looked up. The registry
imports no part (``tests/unit/test_layering.py``): the parts import it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.util
import re
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = [
    "KINDS", "Kind", "laws", "plants", "controllers", "observers", "actuators", "metric_families", "metrics",
    "reports", "commands", "reproductions", "gym_ids", "PLUGIN_GROUP", "INDEX", "NAME_RULE",
    "load", "load_entry_points", "load_plugin", "load_plugin_file", "import_package_modules", "indexes",
    "Subcommand", "MetricFunction", "Family", "Reproduction", "GymId",
    "paper_metrics", "all_metrics", "metric_units", "report_names", "command_index", "reproduction_index",
    "index_text",
]

NAME_RULE = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")
"""The one naming rule of every kind: a letter, then letters, digits, ``_`` and ``-``."""

_lock = threading.RLock()  # the one lock of every loader and cache (held while a plugin imports), any thread
_entries = threading.Lock()  # held only to change the entries, never while importing: a part registered
# by a thread that imports its module directly cannot wait on a load holding _lock (that could deadlock)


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
    """A paper's metric function ``fn(data, settings, windows) -> dict``: its metrics ``name -> (unit,
    meaning)`` and the signals it reads."""

    fn: Callable
    names: dict[str, tuple[str, str]]
    needs: tuple[str, ...]  # "topic:field" (or "topic"): the run is handed to it when one of them is logged

    @property
    def key(self) -> str:
        """``module.function``: the order metrics are computed in."""
        return f"{self.fn.__module__}.{self.fn.__qualname__}"


@dataclass(frozen=True)
class Family:
    """A generic metric family: the function computing its metrics (per tracked coordinate or not) and their
    ``name -> (unit, meaning)``."""

    fn: Callable
    names: dict[str, tuple[str, str]]
    per_coordinate: bool = False


@dataclass(frozen=True)
class Reproduction:
    """A paper's reproduction: ``reproduce(out, quick, progress)`` of ``module``, run by ``mjfriction report``
    and by its own subcommand ``<name>``."""

    name: str
    title: str
    module: str
    description: str = ""
    quick_help: str = "a shorter run"


@dataclass(frozen=True)
class GymId:
    """A shipped scenario as a Gymnasium id: ``mjfriction/<name>-v0``."""

    name: str
    scenario: str  # the scenario's path
    max_episode_steps: int

    @property
    def id(self) -> str:
        """The Gymnasium id, ``mjfriction/<name>-v0``."""
        return f"mjfriction/{self.name}-v0"


def _owner(obj: Any) -> str:
    if not hasattr(obj, "__qualname__") and getattr(obj, "path", None):  # a part read from a file: the file
        return str(obj.path)
    if isinstance(obj, Reproduction):
        return obj.module
    if isinstance(obj, GymId):
        return obj.scenario
    if isinstance(obj, (MetricFunction, Family)):  # an entry wrapping a function: the function
        obj = obj.fn
    elif isinstance(obj, Subcommand):
        obj = obj.run
    if isinstance(obj, tuple):  # controllers and observers: (class, parameters)
        obj = obj[0]
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"


class Kind:
    """One kind of part: its entries by name and its three doors, :meth:`register`, :meth:`get`, :meth:`names`.

    Parameters
    ----------
    name
        The kind's name (:data:`KINDS`, the index files' tables).
    what
        The word its messages use ("friction law").
    make
        ``make(part, **info) -> (names, entry)``: the names the part is registered under (its aliases too) and
        the entry stored for each; raises TypeError for a part this kind does not take.
    group
        The entry-point group of single parts of this kind (None: they come in plugin packages only).
    fold
        The form in which two names clash (default: as written; actuators ignore case, ``-`` and ``_``).
    entries
        The entries it starts with (``observers``: ``"none"``).
    reads
        Whether a part may be given as data (a file's path) that :attr:`read` turns into the part: ``read`` is
        installed by the package that owns the format (:mod:`mjfriction.actuators.description`), loaded as
        the kind's plugin when needed, so that the registry imports no part.
    """

    def __init__(self, name: str, what: str, make: Callable, group: str | None = None,
                 fold: Callable[[str], str] = str, entries: dict | None = None, reads: bool = False):
        self.name, self.what, self.group, self._make, self._fold = name, what, group, make, fold
        self.reads = reads
        self.read: Callable | None = None  # installed by the package that owns the kind's file format
        self.entries: dict[str, Any] = dict(entries or {})
        self.by: dict[str, str] = {}  # name -> the module that registered it (what a plugin's index lists)

    def register(self, part: Any = None, /, **info) -> Any:
        """Register ``part`` and return it; without it, the decorator that registers what it decorates.

        A name outside :data:`NAME_RULE` or taken by another part is refused, every name of the part or none
        (the same part registered again, as a module imported twice does, is harmless).

        Parameters
        ----------
        part
            The part: a law, plant, controller or observer class, an actuator description (or its file's
            path: the description read is returned), a metric, report or subcommand function, a reproduction's
            module name, a scenario's path (Gymnasium ids).
        **info
            What the kind needs beside the part: ``name=``, ``params=`` (controllers, observers); ``table=``,
            ``needs=`` (metrics); ``table=``, ``per_coordinate=`` (metric families); ``name=`` (reports);
            ``name=``, ``help=``, ``description=``, ``configure=``, ``preload=`` (subcommands); ``name=``,
            ``title=``, ``description=``, ``quick_help=`` (reproductions); ``name=``, ``max_episode_steps=``
            (Gymnasium ids).
        """
        if part is None:
            return lambda p: self.register(p, **info)
        if self.reads and self.read is None:
            load(self.name)  # the kind's own plugin installs its reader (actuators: mjfriction.actuators)
        if self.read is not None:
            part = self.read(part)
        names, entry = self._make(part, **info)
        with _entries:
            for name in names:
                if not isinstance(name, str) or not NAME_RULE.fullmatch(name):
                    raise ValueError(f"a {self.what} needs a name of letters, digits, '_' and '-' starting with a "
                                     f"letter (got {name!r} for {part!r})")
                taken = next((v for k, v in self.entries.items() if self._fold(k) == self._fold(name)), None)
                if taken is not None and _owner(taken) != _owner(entry):
                    raise ValueError(f"the {self.what} name {name!r} is taken by {_owner(taken)}; "
                                     f"{_owner(entry)} needs another")
            by = _caller()
            for name in names:
                self.entries[name] = entry
                self.by.setdefault(name, by)
        return part

    def get(self, name: str) -> Any:
        """The entry ``name``, its plugin imported for it; KeyError naming the known ones where there is none."""
        if name not in self.entries:
            _load_owner(self.name, name)
        try:
            return self.entries[name]
        except KeyError:
            raise KeyError(f"no {self.what} {name!r}; the {self.what}s: {', '.join(self.names())}") from None

    def names(self) -> list[str]:
        """Every name of this kind (each plugin that may have some loaded), in registration order."""
        load(self.name)
        return list(self.entries)

    # the entries as a read-only mapping, for the code that lists or looks up what is loaded already
    def __contains__(self, name: object) -> bool:
        """Whether ``name`` is registered so far (nothing loaded for it)."""
        return name in self.entries

    def __getitem__(self, name: str) -> Any:
        """The entry ``name`` registered so far (KeyError otherwise; :meth:`get` loads its plugin)."""
        return self.entries[name]

    def __iter__(self) -> Iterator[str]:
        """The names registered so far."""
        return iter(self.entries)

    def __len__(self) -> int:
        """How many names are registered so far."""
        return len(self.entries)

    def keys(self):
        """The names registered so far (nothing loaded for it)."""
        return self.entries.keys()

    def items(self):
        """``(name, entry)`` of what is registered so far (nothing loaded for it)."""
        return self.entries.items()

    def values(self):
        """The entries registered so far (nothing loaded for it; a part with aliases once per name)."""
        return self.entries.values()

    def __repr__(self) -> str:
        """The kind and its names so far."""
        return f"<mjfriction {self.what}s: {', '.join(self.entries)}>"


def _caller() -> str:
    """The module that called into the registry (the first frame outside this file)."""
    frame = sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__") == __name__:
        frame = frame.f_back
    return frame.f_globals.get("__name__", "?") if frame is not None else "?"


def _derives(cls: Any, module: str, name: str) -> bool:
    """Whether ``cls`` is a class with ``module.name`` among its bases, told without importing that module
    (the registry imports no part: the parts import it, so it cannot close an import circle)."""
    return isinstance(cls, type) and any(b.__module__ == module and b.__name__ == name for b in cls.__mro__)


def _law(cls, **info):
    if info or not (_derives(cls, "mjfriction.friction.base", "FrictionLaw") and dataclasses.is_dataclass(cls)):
        raise TypeError(f"laws.register takes a FrictionLaw dataclass (its name its `name`), got {cls!r} {info}")
    return (cls.name,), cls


def _plant(cls, **info):
    if info or not _derives(cls, "mjfriction.plants.base", "Plant"):
        raise TypeError(f"plants.register takes a Plant subclass (its name its `model_name`), got {cls!r} {info}")
    return (cls.model_name,), cls


def _typed(what: str):
    def make(cls, name: str | None = None, params: type | None = None):
        p = params if params is not None else getattr(cls, "Params", None)
        if p is not None and not dataclasses.is_dataclass(p):
            raise TypeError(f"the {what} {cls.__name__}'s parameters must be a dataclass, got {p!r}")
        key = name or getattr(cls, "name", None)
        if key and not getattr(cls, "name", ""):  # the class knows the name it is registered under
            cls.name = key
        return (key,), (cls, p)
    return make


def _actuator(description, **info):
    if info or not _derives(type(description), "mjfriction.actuators.description", "Description"):
        raise TypeError(f"actuators.register takes a Description or the path of its file, got {description!r}")
    return (description.name, *description.aliases), description


def _metric(fn, table: dict[str, tuple[str, str]], needs: tuple[str, ...] | list[str] = ()):
    return tuple(table), MetricFunction(fn, dict(table), tuple(needs))


def _family(fn, table: dict[str, tuple[str, str]], per_coordinate: bool = False):
    return tuple(table), Family(fn, dict(table), per_coordinate)


def _report(fn, name: str):
    return (name,), fn


def _command(fn, name: str, help: str, description: str, configure: Callable, owner: str | None = None,
             preload: tuple[str, ...] = ()):
    return (name,), Subcommand(name, help, description, configure, fn, owner or fn.__module__, tuple(preload))


def _reproduction(module: str, name: str, title: str, description: str = "", quick_help: str = "a shorter run"):
    return (name,), Reproduction(name, title, module, description or title, quick_help)


def _gym(scenario, name: str, max_episode_steps: int):
    return (name,), GymId(name, str(scenario), int(max_episode_steps))


laws = Kind("laws", "friction law", _law, "mjfriction.laws")
"""``law`` -> friction law class (:class:`~mjfriction.friction.base.FrictionLaw` dataclass)."""
plants = Kind("plants", "plant", _plant, "mjfriction.plants")
"""The scenario's ``model`` -> plant class; other models run on :class:`~mjfriction.plants.mjcf.MjcfPlant`."""
controllers = Kind("controllers", "controller", _typed("controller"), "mjfriction.controllers")
"""``controller.type`` -> (controller class, parameter dataclass); constructed as ``cls(params, constants,
period, resolutions, input_delay, contract=...)``; ``register(cls, name=, params=)`` (defaults: the class's
``name`` and ``Params``)."""
observers = Kind("observers", "observer", _typed("observer"), "mjfriction.observers",
                 entries={"none": (None, None)})
"""``observer.type`` -> (observer class, parameter dataclass); ``"none"``: no observer; constructed as
``cls(params, constants, period)``."""
actuators = Kind("actuators", "actuator description", _actuator, "mjfriction.actuators",
                 fold=lambda n: n.lower().replace("-", "").replace("_", ""), reads=True)
"""Actuator description name (and each alias) -> :class:`~mjfriction.actuators.description.Description`."""
metric_families = Kind("metric_families", "metric", _family)
"""Generic metric name -> its :class:`Family` (:mod:`mjfriction.analysis.metrics`)."""
metrics = Kind("metrics", "metric", _metric)
"""A paper's metric name -> its :class:`MetricFunction` (``register(fn, table=, needs=)``: its metrics join the
summary of every run that logged what it ``needs``)."""
reports = Kind("reports", "sweep report", _report)
"""Sweep report name (a sweep file's ``[sweep] report``) -> ``fn(rows, sweep, out_dir) -> files``."""
commands = Kind("commands", "subcommand", _command)
"""CLI subcommand -> :class:`Subcommand` (``register(run, name=, help=, description=, configure=)``)."""
reproductions = Kind("reproductions", "reproduction", _reproduction)
"""Reproduction name (its subcommand too) -> :class:`Reproduction` (``register(module, name=, title=, ...)``)."""
gym_ids = Kind("gym_ids", "Gymnasium scenario", _gym)
"""Shipped scenario name -> :class:`GymId` (:mod:`mjfriction.envs.registration`)."""

KINDS: dict[str, Kind] = {k.name: k for k in (laws, plants, controllers, observers, actuators, metric_families,
                                             metrics, reports, commands, reproductions, gym_ids)}
"""Every kind of part, by the name the index files and :func:`load` use."""

PLUGIN_GROUP = "mjfriction.plugins"
"""The entry-point group of plugin packages (each registers whatever it has when imported)."""

INDEX = "index.toml"
"""The file in a plugin package listing what it registers (generated from its registrations by
:func:`index_text`), so that the registry lists its parts without importing it."""

_loaded: set[str] = set()  # the sources loaded: "group:<entry-point group>", "plugin:<name>"
_cache: dict[str, Any] = {}  # "plugins", "indexes": read once per process (under the lock)
_plugin_files: dict[str, object] = {}  # a plugin file's resolved path -> its module


# -- the loader ------------------------------------------------------------------------------------------------

def _plugins() -> dict[str, str]:
    """Plugin name -> its package, by the entry-point group :data:`PLUGIN_GROUP`: this distribution's first (so
    that a user's part cannot take a shipped name before the shipped part is loaded), then by name; read once
    per process (scanning the installed distributions costs about 5 ms, and every run's metrics ask)."""
    with _lock:
        if "plugins" not in _cache:
            eps = metadata.entry_points(group=PLUGIN_GROUP)
            ours = {ep.name for ep in eps if getattr(ep.dist, "name", "") == "mjfriction"}
            _cache["plugins"] = {ep.name: ep.value.split(":")[0]
                                 for ep in sorted(eps, key=lambda e: (e.name not in ours, e.name))}
        return _cache["plugins"]


def _index_file(module: str) -> Path:
    """Where a plugin's index lies: ``index.toml`` beside a package's ``__init__.py``, ``<module>.index.toml``
    beside a plugin that is a module."""
    spec = importlib.util.find_spec(module)  # imports the parent packages only
    if spec.submodule_search_locations:
        return Path(list(spec.submodule_search_locations)[0]) / INDEX
    return Path(spec.origin).with_suffix("." + INDEX)


def _index_path(module: str) -> Path | None:
    where = _index_file(module)
    return where if where.is_file() else None


def indexes() -> dict[str, dict | None]:
    """Plugin name -> its parsed :data:`INDEX` (None: it ships none), read once per process without importing
    the plugins (treat it as read-only)."""
    import tomllib

    with _lock:
        if "indexes" not in _cache:
            out = {}
            for plugin, module in _plugins().items():
                where = _index_path(module)
                out[plugin] = tomllib.loads(where.read_text(encoding="utf-8")) if where is not None else None
            _cache["indexes"] = out
        return _cache["indexes"]


def load(*kinds: str, plugin: str | None = None, all_plugins: bool = False) -> None:
    """The one loader, once per source and process, under the one lock: for ``kinds`` (names of :data:`KINDS`)
    the single-part entry points and the plugin packages that may register such parts (those whose index lists
    some, and those without an index); the plugin ``plugin``; or every plugin (``all_plugins``). A broken entry
    point raises, naming itself."""
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"no registry kind {sorted(unknown)}; the kinds: {', '.join(KINDS)}")
    with _lock:
        wanted = [plugin] if plugin is not None else []
        if all_plugins or kinds:
            for name, index in indexes().items():
                if all_plugins or index is None or any(index.get(k) for k in kinds):
                    wanted.append(name)
        modules = _plugins()
        for name in wanted:
            if f"plugin:{name}" not in _loaded:
                _loaded.add(f"plugin:{name}")
                importlib.import_module(modules[name])
        for kind in kinds:
            group = KINDS[kind].group
            if group is not None and f"group:{group}" not in _loaded:
                _loaded.add(f"group:{group}")
                for ep in sorted(metadata.entry_points(group=group), key=lambda e: e.name):
                    try:
                        part = ep.load()
                    except Exception as e:  # noqa: BLE001 - say which plugin failed, whatever it raised
                        raise ImportError(f"mjfriction plugin {ep.name!r} ({ep.group} = {ep.value!r}) failed to "
                                          f"load: {type(e).__name__}: {e}") from e
                    KINDS[kind].register(part, **({"name": ep.name} if kind in ("controllers", "observers")
                                                  else {}))


def _load_owner(kind: str, name: str) -> None:
    """Import the plugin whose index lists ``name`` among its ``kind`` (every plugin of that kind where none
    does: one without an index may register it)."""
    owner = next((p for p, index in indexes().items() if index is not None and name in index.get(kind, {})), None)
    if owner is not None:
        load(plugin=owner)
    else:
        load(kind)


def load_entry_points() -> None:
    """Load the installed single parts (laws, plants, controllers, observers, actuators) and the plugin packages
    that register such parts, once per process: what a scenario's validation needs."""
    load("laws", "plants", "controllers", "observers", "actuators")


def load_plugin(plugin: str) -> None:
    """Import the plugin package named ``plugin`` in :data:`PLUGIN_GROUP` (its parts register themselves)."""
    load(plugin=plugin)


def import_package_modules(package: str, path) -> None:
    """Import every module of a package (its ``__name__`` and ``__path__``), so that each part a module
    defines registers itself by its decorator: adding a law, plant, controller or observer is adding its
    module, nothing else."""
    import pkgutil

    for mod in pkgutil.iter_modules(path):
        if not mod.ispkg and not mod.name.startswith("_"):
            importlib.import_module(f"{package}.{mod.name}")


def load_plugin_file(path: str | Path, key: str = "--plugin", file: str | None = None) -> None:
    """Import the Python file ``path`` once per process (its decorators register its laws, controllers and
    observers): ``mjfriction run --plugin FILE`` and a scenario's ``[plugins] files``. A file that is missing
    or fails to import is a :class:`~mjfriction.errors.ConfigError` on ``key`` (of ``file``), one line."""
    from .errors import ConfigError

    resolved = Path(path).expanduser().resolve()
    with _lock:
        if str(resolved) in _plugin_files:
            return
        if not resolved.is_file() or resolved.suffix != ".py":
            raise ConfigError(key, "an existing Python file (.py) of plugins", got=str(path), has_got=True,
                              file=file)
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


# -- what the listings read: metrics, reports, subcommands, reproductions ---------------------------------------

def _has(data, need: str) -> bool:
    topic, _, field = need.partition(":")
    group = data.signals.get(topic)
    return group is not None and (not field or field in group)


def paper_metrics(data, settings, windows) -> dict:
    """The registered paper metrics a run's signals allow: each function whose ``needs`` the run logged (its
    plugin imported for it then), in the order of their keys, so that the summary is the same in any process."""
    out: dict = {}
    if windows is None:
        return out
    for plugin, index in indexes().items():
        declared = index.get("metrics") if index is not None else {}
        if declared is not None and (not declared.get("needs") or any(_has(data, n) for n in declared["needs"])):
            load(plugin=plugin)  # a plugin without an index, or one whose metrics read what this run logged
    for entry in sorted({e.key: e for e in metrics.values()}.values(), key=lambda e: e.key):
        if entry.needs and not any(_has(data, n) for n in entry.needs):
            continue
        got = entry.fn(data, settings, windows)
        unknown = set(got) - set(entry.names)
        assert not unknown, f"{entry.key} returned metrics it did not register: {unknown}"
        out.update(got)
    return out


def all_metrics() -> dict[str, tuple[str, str]]:
    """Every metric, generic and the papers' (name -> (unit, meaning)), the papers' read from their indexes."""
    load("metric_families")
    out = {name: fam.names[name] for name, fam in metric_families.items()}
    for plugin, index in indexes().items():
        if index is None:
            load(plugin=plugin)
        for name, (unit, meaning) in (index or {}).get("metrics", {}).get("names", {}).items():
            out[name] = (unit, meaning)
    for name, entry in metrics.items():
        out[name] = entry.names[name]
    return out


def metric_units(names, contract) -> dict[str, tuple[str, str]]:
    """Unit and meaning of each metric in ``names`` (``rms_error``, ``rms_error.elbow``, ...), the coordinate's,
    joint's or command's unit filled in from the plant's ``contract``."""
    known = all_metrics()
    coords = {c.name: c for c in contract.coordinates}
    commands_ = contract.command_units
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
        command = which if which in commands_ else (next(iter(commands_)) if len(commands_) == 1 else "")
        if command and "command unit" in unit:
            unit = unit.replace("command unit", commands_[command])
        out[m] = (unit, doc)
    return out


def report_names() -> list[str]:
    """The names of every sweep report, registered or listed in a plugin's index (none imported)."""
    names = set(reports)
    for index in indexes().values():
        if index is None:
            load("reports")
            names |= set(reports)
        else:
            names |= set(index.get("reports", {}))
    return sorted(names)


def _reproduction_command(r: Reproduction) -> Subcommand:
    """The subcommand ``mjfriction <name> [--quick] [--out DIR]`` of a reproduction (default folder
    ``runs/<name>``)."""
    def configure(p) -> None:
        p.add_argument("--out", help=f"output folder (default runs/{r.name.replace('-', '_')})")
        p.add_argument("--quick", action="store_true", help=r.quick_help)

    def run(args) -> int:
        reproduce = importlib.import_module(r.module).reproduce
        out = Path(args.out) if args.out else Path("runs") / r.name.replace("-", "_")
        files = reproduce(out, quick=args.quick, progress=lambda m: print(m, file=sys.stderr, flush=True))
        print("wrote " + ", ".join(str(p) for p in files.values()))
        return 0
    return Subcommand(r.name, r.title, r.description, configure, run, r.module)


def find_command(name: str) -> Subcommand:
    """The subcommand ``name`` (a reproduction's own included), its plugin imported for it (KeyError: none)."""
    if name not in commands and name not in reproductions:
        listed = any(name in (index or {}).get("reproductions", {}) for index in indexes().values())
        _load_owner("reproductions" if listed else "commands", name)
    if name in reproductions:
        return _reproduction_command(reproductions[name])
    return commands.get(name)


def command_index() -> dict[str, tuple[str, str, str]]:
    """``name -> (help, description, plugin)`` of every plugin's subcommands and reproductions, read from their
    indexes; a plugin without one is imported and its registrations listed."""
    out: dict[str, tuple[str, str, str]] = {}
    for plugin, index in indexes().items():
        if index is None:
            before = set(commands) | set(reproductions)
            load(plugin=plugin)
            out.update({n: (c.help, c.description, plugin) for n, c in commands.items() if n not in before})
            out.update({n: (r.title, r.description, plugin) for n, r in reproductions.items() if n not in before})
            continue
        for name, entry in index.get("commands", {}).items():
            out[name] = (entry["help"], entry["description"], plugin)
        for name, entry in index.get("reproductions", {}).items():
            out[name] = (entry["title"], entry.get("description", entry["title"]), plugin)
    return out


def reproduction_index() -> dict[str, tuple[str, str]]:
    """``name -> (title, module)`` of every reproduction (``mjfriction report`` runs them all), from the plugins'
    indexes (none imported)."""
    out = {}
    for plugin, index in indexes().items():
        if index is None:
            load(plugin=plugin)
        else:
            out.update({n: (e["title"], e["module"]) for n, e in index.get("reproductions", {}).items()})
    out.update({n: (r.title, r.module) for n, r in reproductions.items()})
    return dict(sorted(out.items()))


# -- the plugins' indexes ----------------------------------------------------------------------------------------

def index_text(plugin: str) -> str:
    """The :data:`INDEX` of ``plugin``: what it registers (subcommands, reproductions, reports, metrics and the
    signals they read, and the names of its laws, plants, controllers, observers, actuators, metric families
    and Gymnasium scenarios), in TOML."""
    import json

    module = _plugins()[plugin]
    load(plugin=plugin)

    def mine(kind: Kind, name: str) -> bool:
        by = kind.by.get(name, "")
        return by == module or by.startswith(module + ".")

    def q(v) -> str:
        return json.dumps(v, ensure_ascii=False)

    lines = [f"# What {module} registers, for the registry to list it without importing it.",
             "# Generated from the registrations: mjfriction docs (do not edit).", ""]
    for name, c in commands.items():
        if mine(commands, name):
            lines += [f"[commands.{q(name)}]", f"help = {q(c.help)}", f"description = {q(c.description)}", ""]
    for name, r in reproductions.items():
        if mine(reproductions, name):
            lines += [f"[reproductions.{q(name)}]", f"title = {q(r.title)}", f"description = {q(r.description)}",
                      f"module = {q(r.module)}", ""]
    reps = [n for n in reports if mine(reports, n)]
    if reps:
        lines += ["[reports]"] + [f"{q(n)} = {q(_summary_line(reports[n]))}" for n in reps] + [""]
    fns = sorted({e.key: e for n, e in metrics.items() if mine(metrics, n)}.values(), key=lambda e: e.key)
    if fns:
        needs = sorted({n for e in fns for n in e.needs}) if all(e.needs for e in fns) else []
        lines += ["[metrics]", f"needs = {q(needs)}", ""]
        lines += ["[metrics.names]"] + [f"{q(n)} = {q(list(v))}" for e in fns for n, v in e.names.items()] + [""]
    for kind in (laws, plants, controllers, observers, actuators, metric_families, gym_ids):
        names = [n for n in kind if mine(kind, n)]
        if names:
            lines += [f"[{kind.name}]"] + [f"{q(n)} = true" for n in names] + [""]
    return "\n".join(lines)


def _summary_line(fn: Callable) -> str:
    return ((fn.__doc__ or "").strip().splitlines() or [""])[0]
