"""Scenario files (TOML): loading, ``--set`` overrides and validation.

A scenario names a model and configures every part of a run::

    [scenario]   name, description, model, figure
    [run]        duration, physics_dt, control_period, log_period, seed
    [plant]      the model's physical parameters (see the plant's Params)
    [friction]   law = "<name>" and the law's parameters: the true friction of
                 every frictional joint; [friction.<joint>] tables give a joint
                 its own law or parameters (law = "none": no friction)
    [reference]  type = "ramp" | "hold" | "sine" | "step" | "move" and its parameters,
                 for every tracked coordinate; or [reference.<coordinate>]
    [controller] type = "none" | "wagon_pid" | ... and its gains
    [observer]   type = "none" | "friedland_park" | ... and its gains
    [sensors.<signal>]  quantization, noise_std, delay
    [outputs]    mcap, rerun, plots
    [analysis]   tail, stick_tol, steady_tol (windows of the summary metrics)
    [disturbance] body, start, duration, impulse, direction (optional: an
                 impulsive force on one body)
    [limits]     <signal> = bound (optional: the run stops as diverged when a
                 true signal's magnitude passes its bound)
    [study]      key = "plant.damping", values = [1.0, 2.0, 3.0]  (optional:
                 one run per value, overlaid in one plot)

``model`` is a registered plant (``wagon``, ``dcmotor``), a model folder
under ``models/`` or the path of any MJCF file (relative to the scenario
file), run by :class:`~mjfriction.plants.mjcf.MjcfPlant`.

Loading validates everything: unknown keys, wrong types and out-of-range
values, and a controller or observer that needs a constant, signal, command
or coordinate the plant does not declare, raise
:class:`~mjfriction.errors.ConfigError` naming the file, the key and what was
expected.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import registry
from ..analysis.settings import DEFAULT_TAIL_SHARE, AnalysisSettings
from ..errors import ConfigError, close_names
from ..friction import FrictionLaw, friction_table, make_friction
from ..params import as_dict, build, param
from ..paths import check_name
from ..plants import Contract, check_pairing, resolve_model
from .disturbance import Disturbance, DisturbanceParams, build_limits
from .loop import LoopSettings
from .references import References, make_references
from .sensors import SensorParams

__all__ = [
    "ScenarioInfo",
    "Outputs",
    "Scenario",
    "load_scenario",
    "scenario_from",
    "read_toml",
    "validate_raw",
    "apply_override",
    "parse_overrides",
    "flatten",
    "SECTIONS",
]

SECTIONS = ("scenario", "run", "plant", "friction", "reference", "controller", "observer", "sensors", "outputs",
            "analysis", "disturbance", "limits", "study", "plugins")


@dataclass(frozen=True)
class ScenarioInfo:
    """The ``[scenario]`` table."""

    name: str = param("", unit="", source="scenario", doc="short name (also the default output folder)")
    description: str = param("", unit="", source="scenario", doc="one line shown by `mjfriction list`")
    model: str = param("wagon", unit="", source="scenario",
                       doc="a registered plant (wagon, dcmotor), a model folder under models/, or an MJCF file's path "
                           "(relative to the scenario file)")
    figure: str = param("", unit="", source="scenario", doc="title of the plots (the paper figure they stand for)")

    def validate(self, prefix: str) -> None:
        """Cross-field checks of the table (a ConfigError naming ``prefix``'s key)."""
        if self.name:
            check_name(self.name, f"{prefix}.name")


@dataclass(frozen=True)
class FrictionOptions:
    """Keys of ``[friction]`` beside the law (they belong to no law)."""

    replace_model_friction: bool = param(False, unit="", source="scenario",
                                         doc="zero the model's own joint frictionloss where a law is injected "
                                             "(otherwise refused: both would act); recorded in the log")


@dataclass(frozen=True)
class Outputs:
    """The ``[outputs]`` table."""

    mcap: bool = param(True, unit="", source="scenario", doc="write run.mcap")
    rerun: bool = param(True, unit="", source="scenario", doc="write run.rrd")
    plots: bool = param(True, unit="", source="scenario", doc="write PNG plots")
    flush_every: int = param(100, unit="samples", source="assumed: 1 s of a 100 Hz log, no measurable "
                             "cost; flushing every sample costs +35 % writer time and a 3.6x larger file (P1)",
                             doc="run.mcap reaches the disk every this many samples: a killed run loses at most these")

    def validate(self, prefix: str) -> None:
        """Cross-field checks of the table (a ConfigError naming ``prefix``'s key)."""
        if self.flush_every < 1:
            raise ConfigError(f"{prefix}.flush_every", "an integer of at least 1 (samples)", got=self.flush_every,
                              has_got=True)


@dataclass(frozen=True)
class Study:
    """The optional ``[study]`` table: one run per value of one key."""

    key: str = param("", unit="", source="scenario", doc="dotted key varied by the study, e.g. plant.damping")
    values: tuple[float, ...] = param(
        (), unit="unit of the key", source="scenario", doc="values of the key, one run each"
    )
    label: str = param("", unit="", source="scenario", doc="legend label, '{}' is replaced by the value")

    def validate(self, prefix: str) -> None:
        """Refuse a study without a key and values, or of a key it cannot vary (``prefix``: the table's key in
        messages)."""
        if not self.key or not self.values:
            raise ConfigError(f"{prefix}.key", "a key and a non-empty array of values")
        if self.key.split(".")[0] in ("study", "scenario", "outputs"):
            raise ConfigError(
                f"{prefix}.key",
                "a key of run, plant, friction, reference, controller, observer, sensors, "
                "analysis, disturbance or limits",
                got=self.key,
                has_got=True,
            )


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: a plain value (every part built and checked; the plant its validation compiled is
    handed to the caller, ``load_scenario(..., with_plant=True)``, not kept: :meth:`build_plant` compiles one)."""

    path: str
    info: ScenarioInfo
    run: LoopSettings
    plant: Any
    friction: dict[str, FrictionLaw | None]  # frictional joint -> law (None: none)
    reference: References
    controller_type: str
    controller: Any
    observer_type: str
    observer: Any
    sensors: dict[str, SensorParams]
    outputs: Outputs
    analysis: AnalysisSettings = field(default_factory=AnalysisSettings)
    study: Study | None = None
    disturbance: DisturbanceParams | None = None
    limits: dict[str, float] = field(default_factory=dict)
    raw: dict = field(repr=False, default_factory=dict)
    plant_class: type | None = field(repr=False, default=None)
    model_file: str | None = None  # the MJCF file of a model run by MjcfPlant
    contract: Contract | None = field(repr=False, default=None)
    friction_resolved: dict = field(repr=False, default_factory=dict)
    replace_model_friction: bool = False  # [friction] replace_model_friction: the model's own frictionloss zeroed
    def resolved(self) -> dict[str, Any]:
        """The scenario with every default filled in (as written to the MCAP metadata)."""
        ref = self.reference.resolved()
        out = {"scenario": as_dict(self.info), "run": as_dict(self.run), "plant": as_dict(self.plant),
               "friction": self.friction_resolved,
               "reference": {k: (list(v) if isinstance(v, tuple) else v) for k, v in ref.items()},
               "controller": {"type": self.controller_type, **(as_dict(self.controller) if self.controller else {})},
               "observer": {"type": self.observer_type, **(as_dict(self.observer) if self.observer else {})},
               "sensors": {k: as_dict(v) for k, v in self.sensors.items()},
               "outputs": as_dict(self.outputs), "analysis": as_dict(self.analysis)}
        if self.raw.get("plugins"):  # the user's files this scenario's types came from
            out["plugins"] = copy.deepcopy(self.raw["plugins"])
        if self.disturbance is not None:
            out["disturbance"] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in
                                  as_dict(self.disturbance).items()}
        if self.limits:
            out["limits"] = dict(self.limits)
        return out

    def resolved_json(self) -> str:
        """The scenario with every default filled in, as JSON (the run's ``scenario.resolved.json``)."""
        return json.dumps(self.resolved(), indent=2, ensure_ascii=False)

    def build_plant(self):
        """The scenario's plant, compiled, with its friction injected (the caller closes it). Each call compiles
        its own (about 1.5 ms on every shipped scenario), so the scenario stays a plain value."""
        return self.plant_class(self.plant, self.friction, physics_dt=self.run.physics_dt, model=self.model_file,
                                native=self.run.injection == "native",
                                replace_model_friction=self.replace_model_friction)

    @property
    def random(self) -> bool:
        """Whether the run has a random part: ``run.seed`` seeds the sensors' noise, the only randomness of a
        scenario's run, so a scenario none of whose sensors has ``noise_std > 0`` runs the same for any seed."""
        return any(sp.noise_std > 0 for sp in self.sensors.values())

    def knows(self, key: str) -> bool:
        """Whether the dotted ``key`` names a value of this scenario (for sweep axes)."""
        if key in {k for k, _ in flatten(self.resolved())}:
            return True
        parts = key.split(".")
        if len(parts) == 3 and parts[0] == "friction" and parts[1] in self.friction:  # friction.<joint>.<param>
            law = self.friction[parts[1]]
            return parts[2] == "law" or (law is not None and parts[2] in as_dict(law))
        return False


def parse_overrides(items: list[str] | tuple[str, ...]) -> list[tuple[str, Any]]:
    """Parse ``key.path=value`` items; values are TOML literals (bare words are strings)."""
    out = []
    for item in items:
        if "=" not in item:
            raise ConfigError(item, "an override of the form key.path=value", file="--set")
        key, text = item.split("=", 1)
        key = key.strip()
        if not key or any(not p for p in key.split(".")):
            raise ConfigError(key, "a dotted key path such as plant.mass", file="--set")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            if text.replace("_", "").replace("-", "").isalnum():
                value = text  # bare word: a string
            else:
                raise ConfigError(key, "a TOML literal value (number, true/false, \"string\", [array])",
                                  file="--set", got=text, has_got=True) from None
        out.append((key, value))
    return out


def _python_overrides(items: Mapping[str, Any]) -> list[tuple[str, Any]]:
    """``set={...}`` of the Python API as ``(key, value)`` pairs (numpy scalars and tuples made TOML-like)."""
    out = []
    for key, value in items.items():
        if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
            raise ConfigError(str(key), "a dotted key path such as plant.mass", file="--set")
        if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalar or 0-d array
            value = value.item() if getattr(value, "ndim", 0) == 0 else value.tolist()
        if isinstance(value, tuple):
            value = list(value)
        out.append((key, value))
    return out


def is_selector(key: str) -> bool:
    """Whether dotted ``key`` chooses a part's kind: ``friction.law`` (or ``friction.<joint>.law``),
    ``controller.type``, ``observer.type``. Setting one to another kind replaces the part's table."""
    parts = key.split(".")
    return (parts[0] == "friction" and parts[-1] == "law" and len(parts) in (2, 3)) or key in (
        "controller.type", "observer.type")


def apply_override(raw: dict, key: str, value: Any) -> None:
    """Set dotted ``key`` of a raw scenario dict to ``value`` (creating tables). A table value is set key by key
    (merged, as a sweep's ``[set]`` table is); a selector (:func:`is_selector`) set to another kind than the
    table's replaces the table (the old kind's parameters would not fit the new one), keeping ``[friction]``'s
    options."""
    if isinstance(value, dict) and value:
        for k, v in order_overrides(flatten_overrides({key: value})):
            apply_override(raw, k, v)
        return
    parts = key.split(".")
    node = raw
    for p in parts[:-1]:
        nxt = node.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ConfigError(key, f"'{p}' to be a table", file="--set")
        node = nxt
    if is_selector(key) and node.get(parts[-1]) != value:
        keep = _FRICTION_OPTIONS if parts[0] == "friction" and len(parts) == 2 else ()
        for k in [k for k in node if k not in keep]:
            del node[k]
    node[parts[-1]] = value


def flatten_overrides(items: Mapping[str, Any]) -> list[tuple[str, Any]]:
    """``(dotted key, value)`` pairs of overrides whose values may be tables (an empty table stays a value)."""
    out = []
    for k, v in items.items():
        if isinstance(v, dict) and v:
            out.extend(flatten_overrides({f"{k}.{kk}": vv for kk, vv in v.items()}))
        else:
            out.append((k, v))
    return out


def order_overrides(pairs) -> list[tuple[str, Any]]:
    """``pairs`` with the selectors first (stable): a kind set in the same layer as its parameters takes them
    in any order."""
    pairs = list(pairs)
    return [p for p in pairs if is_selector(p[0])] + [p for p in pairs if not is_selector(p[0])]


def _table(raw: dict, name: str) -> dict:
    t = raw.get(name, {})
    if not isinstance(t, dict):
        raise ConfigError(name, "a table", got=t, has_got=True)
    return t


def read_toml(path: Path, expected: str) -> dict:
    """A TOML file's tables, or a ConfigError naming the file (missing, not TOML, not UTF-8)."""
    if not path.is_file():
        from ..paths import did_you_mean

        raise ConfigError("", expected + did_you_mean(str(path)), file=str(path))
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise ConfigError("", f"valid TOML ({e})", file=str(path)) from None
    except UnicodeDecodeError:
        raise ConfigError("", "a UTF-8 text file", file=str(path)) from None


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = (),
                  set: Mapping[str, Any] | None = None, plugins=(), *,  # noqa: A002 - the API's name
                  with_plant: bool = False) -> Scenario | tuple[Scenario, Any]:
    """Load, override and validate a scenario file.

    Parameters
    ----------
    path
        The TOML file, or the name of a shipped scenario (``mjfriction list``).
    overrides
        ``key.path=value`` strings applied on top of the file (``--set``).
    set
        ``{"key.path": value}`` with Python values (numbers, bools, strings, lists), applied after
        ``overrides``; errors name them as ``--set`` too.
    plugins
        Python files of laws, controllers and observers to import first (``--plugin``): added to the
        scenario's ``[plugins] files``.
    with_plant
        Return ``(scenario, plant)``: the plant the validation compiled to check the model (closed, None for a
        study), for :func:`~mjfriction.run.runner.run_scenario`'s ``plant`` (the model compiled once).

    Raises
    ------
    ConfigError
        Naming the file (or ``--set``), the key and what was expected.
    """
    from ..paths import resolve_file

    path = resolve_file(path)
    raw = read_toml(path, "an existing scenario file, or the name of a shipped one (mjfriction list)")
    pairs = parse_overrides(overrides) + _python_overrides(set or {})
    return scenario_from(with_plugins(raw, plugins), str(path), [(pairs, lambda e: e.with_file("--set"))],
                         with_plant=with_plant)


def scenario_from(raw: dict, path: str, layers=(), *, with_plant: bool = False) -> Scenario | tuple[Scenario, Any]:
    """Validate the parsed scenario file ``raw`` (``path`` names it) with layers of overrides applied in order.

    ``layers`` are ``(pairs, relabel)``: ``pairs`` the ``(key, value)`` overrides of one source (``--set``, a
    sweep's ``[set]`` table), ``relabel(error)`` the error to raise when one of them caused it (the last
    layer that set the key is the one in effect); other errors name ``path``. ``raw`` is not modified. With
    ``with_plant``: ``(scenario, plant)``, the plant the validation compiled (closed; :meth:`Plant.open` serves
    it again), so that a run compiles the model once.
    """
    raw = copy.deepcopy(raw)
    try:
        for pairs, _ in layers:
            for key, value in order_overrides(kv for k, v in pairs for kv in flatten_overrides({k: v})):
                apply_override(raw, key, value)
        sc, plant = _validate(raw, path)
        return (sc, plant) if with_plant else sc
    except ConfigError as e:
        for pairs, relabel in reversed(layers):
            if any(key == k or key.startswith(k + ".") or k.startswith(key + ".")
                   for k, _ in pairs for key in (e.key, *e.also)):
                raise relabel(e) from None
        raise e.with_file(path) from None


def load_plugins(raw: dict, path: str) -> None:
    """Import the files of ``[plugins] files`` (paths relative to the scenario file ``path``; absolute ones, e.g.
    ``--plugin``'s, as they are) in this process: a sweep's and a Ray worker's validate the same table."""
    from ..registry import load_plugin_file

    tab = _table(raw, "plugins")
    for k in tab:
        if k != "files":
            raise ConfigError(f"plugins.{k}", "only files = [...] (Python files of laws, controllers, observers)")
    files = tab.get("files", [])
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        raise ConfigError("plugins.files", "an array of paths of Python files", got=files, has_got=True)
    for i, f in enumerate(files):
        p = Path(f)
        load_plugin_file(p if p.is_absolute() else Path(path).parent / p, key=f"plugins.files[{i}]")


def with_plugins(raw: dict, plugins) -> dict:
    """``raw`` with the files ``plugins`` (``--plugin``, made absolute) added to its ``[plugins] files``: so the
    resolved scenario records them and every worker that validates it loads them."""
    if not plugins:
        return raw
    out = copy.deepcopy(raw)
    tab = out.setdefault("plugins", {})
    if not isinstance(tab, dict):
        raise ConfigError("plugins", "a table (files = [...])", got=tab, has_got=True)
    tab["files"] = list(tab.get("files", [])) + [str(Path(p).expanduser().resolve()) for p in plugins]
    return out


def _typed(raw: dict, section: str, kind_of: Any) -> tuple[str, Any]:
    """``(type, validated params or None)`` of a ``[section]`` selected by its ``type`` key."""
    tab = dict(_table(raw, section) or {"type": "none"})
    kind = tab.get("type", "none")
    if kind not in kind_of:
        raise ConfigError(f"{section}.type", "one of " + ", ".join(repr(k) for k in kind_of)
                          + close_names(kind, kind_of) + " (a type of your own: "
                          "register it in a Python file given with --plugin FILE or [plugins] files = [...], or as "
                          "an entry point; docs/api.md)", got=kind, has_got=True)
    if kind == "none":
        if len(tab) > 1:
            raise ConfigError(
                f"{section}." + next(k for k in tab if k != "type"), f"no other key for {section} type 'none'"
            )
        return kind, None
    return kind, build(kind_of[kind][1], tab, section, ignore=("type",))


def validate_raw(raw: dict, path: str) -> Scenario:
    """Validate a scenario given as a parsed TOML dict (``path`` is only for messages)."""
    return _validate(copy.deepcopy(raw), path)[0]


_FRICTION_OPTIONS = tuple(f.name for f in dataclasses.fields(FrictionOptions))


def _info(raw: dict, path: str, v: dict) -> dict:
    info = build(ScenarioInfo, _table(raw, "scenario"), "scenario")
    if not info.name:
        info = ScenarioInfo(name=Path(path).stem, description=info.description, model=info.model, figure=info.figure)
        check_name(info.name, "scenario.name (from the file's name)")
    return {"info": info}


def _run_section(raw: dict, path: str, v: dict) -> dict:
    return {"run": build(LoopSettings, _table(raw, "run"), "run")}


def _plant_section(raw: dict, path: str, v: dict) -> dict:
    plant_cls, model_file = resolve_model(v["info"].model, path)
    try:
        plant = build(plant_cls.Params, _table(raw, "plant"), "plant")
    except ConfigError:
        if model_file is not None:  # a model file that is not MJCF is the error to name (scenario.model)
            plant_cls.declare(plant_cls.Params(), model_file)
        raise
    return {"plant_class": plant_cls, "model_file": model_file, "plant": plant,
            "contract": plant_cls.declare(plant, model_file)}


def _friction_section(raw: dict, path: str, v: dict) -> dict:
    ftab = dict(_table(raw, "friction"))
    options = build(FrictionOptions, {k: ftab.pop(k) for k in _FRICTION_OPTIONS if k in ftab}, "friction")
    joints = v["contract"].friction_joints
    friction, common = make_friction(ftab, joints, "friction")
    per_joint = any(isinstance(x, dict) for x in ftab.values()) or len(joints) > 1
    resolved = friction_table(friction, common, "law" in ftab, per_joint)
    if options.replace_model_friction:
        resolved["replace_model_friction"] = True
    return {"friction": friction, "friction_resolved": resolved,
            "replace_model_friction": options.replace_model_friction}


def _reference_section(raw: dict, path: str, v: dict) -> dict:
    return {"reference": make_references(_table(raw, "reference"), v["contract"].coordinates, "reference")}


def _parts_section(raw: dict, path: str, v: dict) -> dict:
    """The controller and the observer, each paired with the plant's contract."""
    ctype, controller = _typed(raw, "controller", registry.controllers)
    otype, observer = _typed(raw, "observer", registry.observers)
    for section, kind, params, kind_of in (("controller", ctype, controller, registry.controllers),
                                           ("observer", otype, observer, registry.observers)):
        cls = kind_of[kind][0]
        if cls is not None:
            check_pairing(v["contract"], cls, section, kind)
            check = getattr(cls, "check_contract", None)
            if check is not None:
                check(params, v["contract"], section)
    if getattr(controller, "velocities", None) == "observer" and otype == "none":
        raise ConfigError("controller.velocities", "an [observer] that estimates the velocities (type = "
                          "'reduced_order' or 'full_order') when velocities = 'observer'", got="observer", has_got=True)
    return {"controller_type": ctype, "controller": controller, "observer_type": otype, "observer": observer}


def _sensors_section(raw: dict, path: str, v: dict) -> dict:
    available = v["contract"].signal_units
    sensors = {}
    for name, sub in _table(raw, "sensors").items():
        if name not in available:
            raise ConfigError(f"sensors.{name}", "a measurable signal: " + ", ".join(available))
        if not isinstance(sub, dict):
            raise ConfigError(f"sensors.{name}", "a table", got=sub, has_got=True)
        sensors[name] = build(SensorParams, sub, f"sensors.{name}")
    return {"sensors": sensors}


def _outputs_section(raw: dict, path: str, v: dict) -> dict:
    return {"outputs": build(Outputs, _table(raw, "outputs"), "outputs")}


def _analysis_section(raw: dict, path: str, v: dict) -> dict:
    analysis = build(AnalysisSettings, _table(raw, "analysis"), "analysis")
    given = "tail" in _table(raw, "analysis")
    if not given:
        analysis = fitted_tail(analysis, v["run"].duration)
    problem = window_problem(v["run"].duration, analysis, given)
    if problem:
        raise ConfigError(problem[0], problem[1], got=problem[2], has_got=True, also=("run.duration",))
    return {"analysis": analysis}


def _optional_sections(raw: dict, path: str, v: dict) -> dict:
    """``[study]``, ``[disturbance]`` (present or not) and ``[limits]``."""
    return {"study": build(Study, _table(raw, "study"), "study") if "study" in raw else None,
            "disturbance": (build(DisturbanceParams, _table(raw, "disturbance"), "disturbance")
                            if "disturbance" in raw else None),
            "limits": build_limits(_table(raw, "limits"), v["contract"].signal_units)}


VALIDATION = (_info, _run_section, _plant_section, _friction_section, _reference_section, _parts_section,
              _sensors_section, _outputs_section, _analysis_section, _optional_sections)
"""The scenario's sections, validated in this order, each from the file's tables and what the ones before it
gave (the plant's contract for the friction, the reference, the parts and the sensors): the first error is
the one reported."""


def _validate(raw: dict, path: str) -> tuple[Scenario, Any]:
    """The validated scenario, and the plant its validation compiled to check the model (closed; None for a
    study, whose variants each compile their own): handed to the caller, not kept on the scenario."""
    registry.load_entry_points()  # installed plugins' laws, controllers and observers (once per process)
    load_plugins(raw, path)  # the scenario's own plugin files ([plugins] files), before any type is looked up
    if "sweep" in raw and "scenario" not in raw:
        raise ConfigError("sweep", "a scenario file (this is a sweep file: run it with `mjfriction sweep`)")
    for key in raw:
        if key not in SECTIONS:
            raise ConfigError(key, "one of the sections " + ", ".join(SECTIONS))
    v: dict = {}
    for section in VALIDATION:
        v.update(section(raw, path, v))
    sc = Scenario(path=path, raw=raw, **v)
    run, study, disturbance = v["run"], v["study"], v["disturbance"]
    if study is not None and study.key == "run.seed" and not sc.random:
        raise ConfigError("study.key", "a key other than run.seed for a scenario with no random part (run.seed "
                          "feeds the sensors' noise alone, and no sensor here has noise_std > 0: every seed would "
                          "give the same run)", got=study.key, has_got=True)
    plant = None
    if study is not None:
        for value in study.values:  # every variant must validate too
            variant(sc, value)
    else:  # the model must compile with these parameters (MuJoCo's own checks: masses, inertias, ...)
        plant = sc.build_plant()
        try:
            if disturbance is not None:  # the body must exist, the window fall on control periods
                Disturbance(disturbance, plant, run.control_period)
        finally:
            plant.close()
    return sc, plant


def fitted_tail(analysis: AnalysisSettings, duration: float) -> AnalysisSettings:
    """The default tail on a run of ``duration`` s: ``analysis.tail``, or the run's last ``DEFAULT_TAIL_SHARE``
    where that is shorter (the default 20 s of a 10 s run would be its start-up)."""
    return dataclasses.replace(analysis, tail=min(analysis.tail, DEFAULT_TAIL_SHARE * duration))


def window_problem(duration: float, analysis: AnalysisSettings, tail_given: bool) -> tuple[str, str, float] | None:
    """``(key, expected, value)`` where an analysis window cannot lie within a run of ``duration`` s: a tail
    given (``tail_given``) longer than the run, an RMS window starting or ending after it; None when they fit.
    A tail not given fits by construction (:func:`fitted_tail`)."""
    eps = 1e-9 * max(1.0, duration)
    if tail_given and analysis.tail > duration + eps:
        return ("analysis.tail", f"a tail window no longer than the run (run.duration = {duration:g} s; shorten "
                "analysis.tail with the run: the *_tail metrics summarise the run's end)", analysis.tail)
    if analysis.rms_start > duration + eps:
        return ("analysis.rms_start", f"an RMS window starting within the run (run.duration = {duration:g} s)",
                analysis.rms_start)
    if analysis.rms_length > 0 and analysis.rms_start + analysis.rms_length > duration + eps:
        return ("analysis.rms_length", f"an RMS window ending within the run (rms_start + rms_length <= run.duration "
                f"= {duration:g} s)", analysis.rms_length)
    return None


def flatten(table: dict, prefix: str = "") -> list[tuple[str, Any]]:
    """``(dotted key, value)`` of every leaf of a nested table (``{"a": {"b": 1}}`` -> ``[("a.b", 1)]``)."""
    out = []
    for k, v in table.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.extend(flatten(v, key))
        else:
            out.append((key, v))
    return out


def variant(sc: Scenario, value: float) -> Scenario:
    """The scenario with its study key set to ``value`` (and no study)."""
    raw = copy.deepcopy(sc.raw)
    raw.pop("study", None)
    apply_override(raw, sc.study.key, value)
    try:
        return _validate(raw, sc.path)[0]
    except ConfigError as e:
        raise ConfigError(
            "study.values", f"values valid for {sc.study.key} ({e.expected})", got=value, has_got=True
        ) from None
