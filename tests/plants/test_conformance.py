"""The registry's conformance test: every entry of every kind (:data:`mjfriction.registry.KINDS`) held to its
kind's contract, as dm_control's suite test walks every domain. A part registered in the process (a user's
included) gets it for free; a kind added to the table without a contract fails here.

The contracts: a law's parameters carry units and sources, its docs line and source are set, and it has a
kernel in the engine plugin's table with the same states and parameters (or is refused by it, so the plants
take the Python path); a plant's model folder has a README and a dated CHANGELOG and the plant is what the
scenario's ``model`` resolves to; a controller or observer runs on a shipped plant that offers what it
declares, reading only that and commanding exactly the plant's commands (finite); an actuator description is
found by its name and every constant it uses has a source; a metric function documents its metrics with a
unit and a meaning and reads only the signals it declares it needs; a sweep report and a subcommand are
documented and a subcommand's parser builds and prints its help; a reproduction has its ``reproduce`` and its
full form's criteria. Deeper per-kind checks live beside their subjects: each kernel bit for bit against its
Python law (tests/plants/test_engine_plugin.py), each model stepping without warnings (tests/plants/test_models.py).

Mutations caught: a kind without a contract; a law parameter without a unit or source; a kernel whose states
or parameter order differ from the class; a plant without its README or CHANGELOG; a controller or observer no
plant can run, or one that reads an undeclared signal or returns a command the plant lacks; a description
constant without a source; a metric without a unit; a subcommand whose parser fails; a reproduction without
its criteria file.
"""

import argparse
import dataclasses
import importlib
import importlib.util
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mjfriction import registry
from mjfriction.run.scenario import load_scenario

registry.load(*registry.KINDS, all_plugins=True)


def _entries() -> list[tuple[str, str]]:
    from mjfriction.actuators.description import known

    known()
    out = []
    for kind, k in registry.KINDS.items():
        out += [(kind, n) for n in sorted(k.entries) if not (kind == "observers" and n == "none")]
    return out


ENTRIES = _entries()


class _Declared(dict):
    """A mapping that refuses every key outside ``allowed`` (an undeclared read is a contract breach)."""

    def __init__(self, values, allowed, what):
        super().__init__(values)
        self.allowed, self.what = set(allowed), what

    def __getitem__(self, k):
        if k not in self.allowed:
            raise AssertionError(f"read undeclared {self.what} {k!r}")
        return super().__getitem__(k)

    def get(self, k, default=None):
        return self[k] if k in self else default


def _reads_only_declared(sc) -> None:
    """Three control periods of ``sc``'s controller and observer on its plant, every mapping they get refusing
    what they did not declare (as built: a part whose needs follow the plant, such as the state feedback's
    positions, declares them on the instance); the commands are exactly the plant's."""
    from mjfriction.controllers import build_controller
    from mjfriction.observers import build_observer
    from mjfriction.registry import controllers as CONTROLLERS

    plant = sc.build_plant()
    try:
        ctl = build_controller(sc.controller_type, sc.controller, plant, sc.run.control_period)
        obs = build_observer(sc.observer_type, sc.observer, plant, sc.run.control_period)
        assert isinstance(ctl, CONTROLLERS[sc.controller_type][0])
        ccls, ocls = ctl, obs  # the declarations as built
        true = plant.true_state()
        coords = [c for c in sc.contract.coordinates]
        for t in (0.0, 0.02, 0.04):
            r_all = sc.reference(t)
            u_prev = {c.name: 0.0 for c in sc.contract.commands}
            est = None
            if obs is not None:
                used = [c for c in coords if c.name in ocls.needs_coordinates]
                est = obs.update(t, _Declared(true, ocls.needs_signals, "signal"),
                                 _Declared(r_all, [k for c in used for k in c.keys], "reference key"),
                                 _Declared(u_prev, ocls.needs_commands, "command"))
            used = coords if ccls.needs_driven_coordinates else [c for c in coords if c.name in ccls.needs_coordinates]
            signals = set(ccls.needs_signals) | ({s for c in used for s in (c.position, c.velocity)}
                                                 if ccls.needs_driven_coordinates else set())
            u = ctl.step(t, _Declared(true, signals, "signal"),
                         _Declared(r_all, [k for c in used for k in c.keys], "reference key"), est)
            assert set(u) == set(sc.contract.command_units)
            assert all(np.isfinite(v) for v in u.values()), u
            if obs is not None:
                obs.applied(u)
    finally:
        plant.close()


def _a_plant_that_offers(section: str, kind: str):
    """The first shipped scenario that, with ``<section>.type = kind``, validates (its plant offers what the
    part declares it needs, the scenario's contract check): the scenario as shipped first, then any."""
    from mjfriction.errors import ConfigError
    from mjfriction.paths import scenarios_dir

    files = [f for f in sorted(scenarios_dir().glob("*.toml")) if "[sweep]" not in f.read_text()]
    uses = [f for f in files if f'type = "{kind}"' in f.read_text()]
    for f in uses + [f for f in files if f not in uses]:
        try:
            return load_scenario(f, [] if f in uses else [f'{section}.type="{kind}"'])
        except ConfigError:
            continue
    return None


@pytest.mark.parametrize("scenario,overrides", [
    ("p1_observer", []), ("p4_pid", []), ("p4_pid", ["observer.type=aec1"]), ("p4_pid", ["observer.type=aec2"]),
    ("p4_pid", ["observer.type=aec3"])])
def test_controllers_and_observers_read_only_what_they_declare(scenario_path, scenario, overrides):
    """The shipped pairings, observers swapped on P4's motor: each part reads only what it declares."""
    _reads_only_declared(load_scenario(scenario_path(scenario), overrides))



# -- each kind's contract --------------------------------------------------------------------------------------

def _documented_params(cls) -> None:
    """Every field of a parameter dataclass declared with params.param: a source, and a unit where it is a
    number (a mode, a switch or a table of gains carries none)."""
    for f in dataclasses.fields(cls):
        meta = f.metadata.get("mjf")
        assert meta is not None, f"{cls.__name__}.{f.name}: declare it with mjfriction.params.param"
        assert meta["source"], f"{cls.__name__}.{f.name}: a source"
        number = isinstance(f.default, (int, float)) and not isinstance(f.default, bool)
        assert meta["unit"] or not number, f"{cls.__name__}.{f.name}: a unit"


def _law(name: str) -> None:
    from mjfriction.engine import laws, plugin_config

    cls = registry.laws[name]
    _documented_params(cls)
    assert cls.summary and cls.source, f"law {name!r}: its summary and source (the docs' table of laws)"
    table = laws()
    if name in table and cls.__module__.startswith("mjfriction.friction."):
        _, nstate, names = table[name]
        assert nstate == cls.n_state and names == tuple(f.name for f in dataclasses.fields(cls)), name
    else:  # a law without a kernel (a user's) is refused by name: the plants take the Python path for it
        try:
            law = cls()
        except TypeError:  # a user's law without defaults
            return
        with pytest.raises(TypeError, match="no kernel"):
            plugin_config(law)


def _plant(name: str) -> None:
    from mjfriction.paths import models_dir
    from mjfriction.plants.base import Plant
    from mjfriction.run.scenario import resolve_model

    cls = registry.plants[name]
    assert issubclass(cls, Plant) and dataclasses.is_dataclass(cls.Params)
    _documented_params(cls.Params)
    folder = models_dir() / name
    assert (folder / "README.md").is_file() and (folder / "CHANGELOG.md").is_file(), f"{folder}: README, CHANGELOG"
    assert resolve_model(name, None)[0] is cls


def _controller_or_observer(section: str):
    def check(name: str) -> None:
        cls, params = (registry.controllers if section == "controller" else registry.observers)[name]
        if params is not None:
            _documented_params(params)
        assert cls.__doc__, f"{section} {name!r}: a docstring"
        sc = _a_plant_that_offers(section, name)
        assert sc is not None, f"no shipped plant offers what {section} {name!r} declares it needs"
        _reads_only_declared(sc)
    return check


def _actuator(name: str) -> None:
    from mjfriction.actuators.description import SETTINGS, find

    d = registry.actuators[name]
    assert find(name) is d and d.title and d.source and Path(d.path).is_file()
    for key in SETTINGS:
        if d.uses(key):
            assert d.source_of(key), f"actuator {name!r}: the source of {key}"


def _metric_function(name: str) -> None:
    from mjfriction.analysis.metrics import METRICS

    entry = registry.metrics.get(name)
    key = entry.key
    assert entry.fn.__doc__ and name in entry.names, key
    assert all(unit and meaning for unit, meaning in entry.names.values()), f"{key}: each metric's unit and meaning"
    assert not set(entry.names) & set(METRICS), f"{key}: a generic metric's name"
    assert entry.needs and all(n.startswith("/") for n in entry.needs), f"{key}: needs = ('/topic:field', ...)"


def _metric_family(name: str) -> None:
    from mjfriction.analysis.metrics import METRICS

    fam = registry.metric_families.get(name)
    assert fam.names[name] == METRICS[name] and all(fam.names[name]), f"{name}: its unit and meaning"
    assert fam in registry.metric_families.values() and callable(fam.fn)


def _gym_id(name: str) -> None:
    from mjfriction.envs.registration import episode_steps

    entry = registry.gym_ids.get(name)
    assert entry.id == f"mjfriction/{name}-v0" and Path(entry.scenario).stem == name
    assert entry.max_episode_steps == episode_steps(tomllib.loads(Path(entry.scenario).read_text("utf-8")))


def _report(name: str) -> None:
    fn = registry.reports.get(name)
    assert callable(fn) and fn.__doc__, f"sweep report {name!r}: documented"
    assert name in registry.report_names()


def _command(name: str) -> None:
    cmd = registry.find_command(name)
    assert cmd.help and cmd.description
    p = argparse.ArgumentParser(prog=f"mjfriction {name}", description=cmd.description)
    cmd.configure(p)
    assert "usage: mjfriction " + name in p.format_help()
    for module in cmd.preload:
        assert importlib.util.find_spec(module) is not None, f"{name}: preload {module}"


def _reproduction(name: str) -> None:
    from mjfriction.reporting.report import full_checks_file

    title, module = registry.reproduction_index()[name]
    assert title and callable(importlib.import_module(module).reproduce)
    assert full_checks_file(module).is_file(), f"{name}: its full form's criteria ({full_checks_file(module)})"
    assert registry.find_command(name).name == name, f"{name}: its subcommand"


CONTRACTS = {"laws": _law, "plants": _plant, "controllers": _controller_or_observer("controller"),
             "observers": _controller_or_observer("observer"), "actuators": _actuator,
             "metrics": _metric_function, "metric_families": _metric_family, "reports": _report,
             "commands": _command, "reproductions": _reproduction, "gym_ids": _gym_id}


def test_every_kind_of_the_registry_has_a_contract():
    """A kind added to the registry's table without a contract here fails."""
    assert set(CONTRACTS) == set(registry.KINDS)
    assert {k for k, _ in ENTRIES} == set(registry.KINDS), "every kind has a shipped entry"


@pytest.mark.parametrize("kind,name", ENTRIES, ids=[f"{k}:{n}" for k, n in ENTRIES])
def test_every_registered_entry_meets_its_kinds_contract(kind, name):
    CONTRACTS[kind](name)


def test_every_subcommand_prints_its_help_from_the_command_line():
    """Through the real entry (subprocess), the top level and one built-in and one paper subcommand."""
    import subprocess
    import sys

    for cmd in ([], ["run"], ["p1-report"]):
        r = subprocess.run([sys.executable, "-m", "mjfriction.cli", *cmd, "--help"], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0 and "usage" in r.stdout, (cmd, r.stderr)
