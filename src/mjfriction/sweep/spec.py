"""Sweep files (TOML): a base scenario, fixed overrides, axes, seeds, metrics, plots.

::

    [sweep]
    name = "stickslip_map"
    scenario = "wagon_pull.toml"          # relative to this file
    metrics = ["regime", "spring_force_ptp_tail"]
    seeds = [0, 1, 2]                     # run.seed of the repetitions
    samples = 0                           # draws of the random axes
    sample_seed = 0                       # seed of those draws
    logs = "auto"                         # auto | all | none
    log_runs = [0]                        # run indices always logged

    [set]                                 # merged into the base scenario
    "run.duration" = 80.0

    [[axis]]                              # grid: explicit values ...
    key = "plant.stiffness"
    values = [1.0, 3.0, 10.0]
    [[axis]]                              # ... or a range ...
    key = "plant.drive_velocity"
    range = [0.05, 2.0]
    num = 8
    scale = "log"
    [[axis]]                              # ... or seeded random samples
    key = "plant.damping"
    sample = "uniform"                    # uniform | loguniform | normal
    low = 0.5
    high = 2.0

    [[plot]]
    kind = "map"                          # map (2 axes) | line (1 axis)
    x = "plant.drive_velocity"
    y = "plant.stiffness"
    metric = "spring_force_ptp_tail"

The runs are the Cartesian product of the grid axes, times ``samples``
draws of the random axes (drawn once, in the driver, from ``sample_seed``),
times the seeds. Every run has an index (its place in that order) and a
``run_id`` (a hash of its base scenario, overrides and seed) by which a restarted sweep
knows what is done.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import registry
from ..analysis.metrics import metric_base, metric_names
from ..errors import ConfigError, close_names
from ..params import build, param
from ..paths import check_name, resolve_file, shipped
from ..run.scenario import Scenario, flatten, parse_overrides, read_toml, scenario_from, window_problem, with_plugins

__all__ = ["SweepInfo", "Axis", "PlotSpec", "Sweep", "Task", "load_sweep", "AUTO_LOG_LIMIT"]

AUTO_LOG_LIMIT = 20
"""``logs = "auto"`` writes every run's logs up to this many runs, none above."""

_SECTIONS = ("sweep", "set", "axis", "plot")
_SWEEPABLE = ("run", "plant", "friction", "reference", "controller", "observer", "sensors", "analysis", "disturbance",
              "limits")


@dataclass(frozen=True)
class SweepInfo:
    """The ``[sweep]`` table."""

    scenario: str = param("", unit="", source="sweep", doc="base scenario file (relative to the sweep file)")
    name: str = param("", unit="", source="sweep", doc="short name (default output folder runs/<name>)")
    description: str = param("", unit="", source="sweep", doc="one line shown by `mjfriction list`")
    figure: str = param("", unit="", source="sweep", doc="title of the sweep's plots")
    metrics: tuple[str, ...] = param((), unit="", source="sweep",
                                     doc="summary metrics collected per run (see the metrics table)")
    seeds: tuple[int, ...] = param((), unit="", source="sweep",
                                   doc="run.seed of each repetition (default: the base scenario's seed)")
    samples: int = param(0, unit="", source="sweep", doc="number of draws of the random axes", min=0)
    sample_seed: int = param(0, unit="", source="sweep", doc="seed of the random axes' draws", min=0)
    logs: str = param("auto", unit="", source="sweep", choices=("auto", "all", "none"),
                      doc=f"per-run logs: all, none, or auto (all up to {AUTO_LOG_LIMIT} runs, else none)")
    log_runs: tuple[int, ...] = param((), unit="", source="sweep", doc="run indices whose logs are always written")
    max_runs: int = param(100_000, unit="runs", min=1,
                          source="assumed: a limit on work (~1 day of 1 s runs on 2 cores); raise it for more",
                          doc="largest number of runs (points x seeds) the sweep may have")
    report: str = param("", unit="", source="sweep",
                        doc="paper report written from the results (tables beside the paper's numbers, figures); "
                            "one of the reports the paper packages register")

    def validate(self, prefix: str) -> None:
        """Cross-field checks of ``[sweep]`` (a ConfigError naming ``prefix``'s key)."""
        if self.name:
            check_name(self.name, f"{prefix}.name")
        if not self.scenario:
            raise ConfigError(f"{prefix}.scenario", "the base scenario file")
        if not self.metrics:
            raise ConfigError(f"{prefix}.metrics", "a non-empty array of metric names")
        known = registry.all_metrics()
        for i, m in enumerate(self.metrics):
            if metric_base(m) not in known:
                raise ConfigError(f"{prefix}.metrics[{i}]", "a metric name (docs/metrics.md)" + close_names(m, known)
                                  + ": " + ", ".join(known), got=m, has_got=True)
        reports = registry.report_names() if self.report else ()
        if self.report and self.report not in reports:
            raise ConfigError(f"{prefix}.report", "one of the registered reports: " + ", ".join(reports),
                              got=self.report, has_got=True)
        if len(set(self.seeds)) != len(self.seeds):
            raise ConfigError(f"{prefix}.seeds", "distinct seeds", got=list(self.seeds), has_got=True)


@dataclass(frozen=True)
class Axis:
    """One ``[[axis]]`` table: a grid (``values`` or ``range``) or a random draw (``sample``)."""

    key: str = param("", unit="", source="sweep", doc="dotted scenario key, e.g. plant.stiffness")
    keys: tuple[str, ...] = param((), unit="", source="sweep",
                                  doc="several keys varied together (zipped): values = [[v1, v2], ...]")
    values: tuple[int | float | str | bool | tuple[int | float | str | bool, ...], ...] = param(
        (), unit="unit of the key", source="sweep", doc="grid values (arrays of len(keys) with keys)")
    range: tuple[float, ...] = param(
        (), unit="unit of the key", source="sweep", doc="[start, stop] of a grid (inclusive)"
    )
    num: int = param(0, unit="", source="sweep", doc="points of a range", min=0)
    scale: str = param("linear", unit="", source="sweep", choices=("linear", "log"),
                       doc="spacing of a range (and of the plot axis)")
    sample: str = param("", unit="", source="sweep", choices=("", "uniform", "loguniform", "normal"),
                        doc="random axis: distribution of its draws")
    low: float = param(math.nan, unit="unit of the key", source="sweep", doc="lower bound (uniform, loguniform)")
    high: float = param(math.nan, unit="unit of the key", source="sweep", doc="upper bound (uniform, loguniform)")
    mean: float = param(math.nan, unit="unit of the key", source="sweep", doc="mean (normal)")
    std: float = param(math.nan, unit="unit of the key", source="sweep", doc="standard deviation (normal)")

    def validate(self, prefix: str) -> None:
        """Cross-field checks of the axis (a ConfigError naming ``prefix``'s key)."""
        if self.keys:
            if self.key:
                raise ConfigError(f"{prefix}.keys", "either key or keys, not both")
            if self.range or self.sample:
                raise ConfigError(f"{prefix}.keys", "values = [[...], ...] with keys (no range or sample)")
            for i, v in enumerate(self.values):
                if not isinstance(v, tuple) or len(v) != len(self.keys):
                    raise ConfigError(f"{prefix}.values[{i}]", f"an array of {len(self.keys)} values (one per key)",
                                      got=v, has_got=True)
        names = self.keys or (self.key,)
        for k in names:
            if not k or any(not p for p in k.split(".")):
                raise ConfigError(f"{prefix}.key", "a dotted scenario key such as plant.stiffness", got=k, has_got=True)
            if k.split(".")[0] not in _SWEEPABLE:
                raise ConfigError(f"{prefix}.key", "a key of " + ", ".join(_SWEEPABLE), got=k, has_got=True)
        if not self.keys and any(isinstance(v, tuple) for v in self.values):
            raise ConfigError(f"{prefix}.values", "single values (arrays only with keys = [...])")
        forms = [bool(self.values), bool(self.range), bool(self.sample)]
        if sum(forms) != 1:
            raise ConfigError(
                prefix, 'exactly one of values = [...], range = [start, stop] (with num) or sample = "..."'
            )
        if self.range:
            if len(self.range) != 2:
                raise ConfigError(f"{prefix}.range", "[start, stop]", got=list(self.range), has_got=True)
            if self.num < 1:
                raise ConfigError(
                    f"{prefix}.num", "the number of points of the range (>= 1)", got=self.num, has_got=True
                )
            if self.scale == "log" and min(self.range) <= 0:
                raise ConfigError(
                    f"{prefix}.range", 'positive bounds for scale = "log"', got=list(self.range), has_got=True
                )
        if self.sample in ("uniform", "loguniform"):
            if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
                raise ConfigError(f"{prefix}.low", f"low < high for sample = \"{self.sample}\"")
            if self.sample == "loguniform" and self.low <= 0:
                raise ConfigError(
                    f"{prefix}.low", 'a positive bound for sample = "loguniform"', got=self.low, has_got=True
                )
        if self.sample == "normal" and not (math.isfinite(self.mean) and math.isfinite(self.std) and self.std > 0):
            raise ConfigError(f"{prefix}.std", "mean and std > 0 for sample = \"normal\"")

    @property
    def random(self) -> bool:
        """Whether the axis draws its values at random."""
        return bool(self.sample)

    @property
    def names(self) -> tuple[str, ...]:
        """The scenario keys this axis sets."""
        return self.keys or (self.key,)

    def assign(self, value) -> tuple[tuple[str, Any], ...]:
        """``(key, value)`` pairs of one axis value."""
        return tuple(zip(self.keys, value, strict=True)) if self.keys else ((self.key, value),)

    def grid(self) -> list:
        """The grid values (a grid axis)."""
        if self.values:
            return list(self.values)
        a, b = self.range
        pts = np.geomspace(a, b, self.num) if self.scale == "log" else np.linspace(a, b, self.num)
        return [float(v) for v in pts]

    def draw(self, rng: np.random.Generator) -> float:
        """One draw (a random axis)."""
        if self.sample == "uniform":
            return float(rng.uniform(self.low, self.high))
        if self.sample == "loguniform":
            return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))
        return float(rng.normal(self.mean, self.std))


@dataclass(frozen=True)
class PlotSpec:
    """One ``[[plot]]`` table."""

    kind: str = param("line", unit="", source="sweep", choices=("line", "map"),
                      doc="line: metric against x (spread over seeds); map: metric over x and y")
    x: str = param("", unit="", source="sweep", doc="axis key on the horizontal axis")
    y: str = param("", unit="", source="sweep", doc="axis key on the vertical axis (map)")
    metric: str = param("", unit="", source="sweep", doc="metric shown (a collected metric)")
    group: str = param("", unit="", source="sweep", doc="line: one curve per value of this axis key")
    regime: bool = param(True, unit="", source="sweep", doc="map: mark the cells by the 'regime' metric if collected")


@dataclass(frozen=True)
class Task:
    """One run of a sweep."""

    index: int
    run_id: str
    overrides: tuple[tuple[str, Any], ...]  # axis values, in axis order
    seed: int
    log: bool

    def label(self) -> str:
        """The run's label: its axis values, ``key=value`` joined."""
        return ", ".join(f"{k}={v!r}" for k, v in self.overrides) + f", seed={self.seed}"


@dataclass(frozen=True)
class Sweep:
    """A validated sweep."""

    path: str
    info: SweepInfo
    base: Scenario
    base_raw: dict = field(repr=False)
    axes: tuple[Axis, ...]
    plots: tuple[PlotSpec, ...]
    tasks: tuple[Task, ...]
    fingerprint: str
    limit: int | None = None  # --limit: the first N runs of the grid's order (not part of the fingerprint)
    axis_overrides: tuple[str, ...] = ()  # --axis KEY=v1,v2,... as given (the axes hold the values)

    @property
    def notes(self) -> tuple[str, ...]:
        """What a reader of the results must know that no row says: several seeds on a scenario with no random
        part (:attr:`Scenario.random`; the sensors' noise, here or on an axis) give the same run each."""
        noise_axis = any(k.startswith("sensors.") and k.endswith(".noise_std") for a in self.axes for k in a.names)
        seeds = sorted({t.seed for t in self.tasks})
        if len(seeds) > 1 and not self.base.random and not noise_axis:
            return (f"its {len(seeds)} seeds give the same run: run.seed feeds the sensors' noise alone, and no "
                    "sensor of this scenario has noise_std > 0 (the std over seeds is 0 by construction)",)
        return ()

    @property
    def name(self) -> str:
        """The sweep's name (``[sweep] name``, or the file's)."""
        return self.info.name

    @property
    def axis_keys(self) -> list[str]:
        """Every key an axis sweeps, in the axes' order."""
        return [k for a in self.axes for k in a.names]

    def unit(self, key: str) -> str:
        """Unit of a scenario key, from its parameter declaration ('' if unknown)."""
        section, _, name = key.partition(".")
        laws = [law for law in self.base.friction.values() if law is not None]
        if section == "friction" and "." in name:  # friction.<joint>.<param>
            joint, _, name = name.partition(".")
            laws = [self.base.friction.get(joint)]
        obj = {"run": self.base.run, "plant": self.base.plant, "friction": laws[0] if laws else None,
               "reference": self.base.reference, "controller": self.base.controller,
               "observer": self.base.observer, "analysis": self.base.analysis}.get(section)
        if obj is None or not dataclasses.is_dataclass(obj):
            return ""
        f = {f.name: f for f in dataclasses.fields(obj)}.get(name)
        return f.metadata.get("mjf", {}).get("unit", "") if f is not None else ""

    def describe(self) -> dict:
        """What identifies the sweep (written to sweep.json; its hash is the fingerprint)."""
        return {"base": self.base.resolved(), "axes": [a.__dict__ for a in self.axes],
                "seeds": sorted({t.seed for t in self.tasks}), "samples": self.info.samples,
                "sample_seed": self.info.sample_seed, "metrics": list(self.info.metrics)}


def run_id(overrides, seed: int, base: str = "") -> str:
    """Stable identity of a run: hash of its base scenario (``base``, a digest of the resolved scenario the sweep
    varies), its overrides and seed, so that the same point of two different sweeps has two ids."""
    text = json.dumps([["base", base]] + [[k, v] for k, v in overrides] + [["run.seed", seed]], sort_keys=False)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def load_sweep(path: str | Path, overrides: list[str] | tuple[str, ...] = (), plugins=(), axes_override=(),
               limit: int | None = None) -> Sweep:
    """Load and validate a sweep file.

    Parameters
    ----------
    path
        The sweep TOML file, or the name of a shipped one (``mjfriction list``).
    overrides
        ``key.path=value`` strings applied to the base scenario (``--set``).
    plugins
        Python files of laws, controllers and observers (``--plugin``): added to the base scenario's
        ``[plugins] files``, so every worker imports them.
    axes_override
        ``KEY=v1,v2,...`` strings (``--axis``): the values of the axis of ``KEY`` (TOML literals) instead of
        the file's; a key no axis sweeps is refused.
    limit
        Run only the first ``limit`` runs, in the sweep's own order (``--limit``); the fingerprint stays
        the sweep's, so a larger limit later resumes the same sweep.

    Raises
    ------
    ConfigError
        Naming the file, the key and what was expected. Values that are
        merely out of range for one run are not errors here: that run is
        recorded as invalid and the sweep goes on.
    """
    path = resolve_file(path)
    fname = str(path)
    raw = read_toml(path, "an existing sweep file, or the name of a shipped one (mjfriction list)")
    try:
        info, axes, plots, set_tab = _sections(raw, path)
    except ConfigError as e:
        raise e.with_file(fname) from None
    axes = _override_axes(axes, axes_override)
    _refuse_swept_sets(axes, overrides)
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        raise ConfigError("--limit", "a number of runs >= 1", got=limit, has_got=True, file="command line")
    # the base: a file beside the sweep file, else a shipped scenario of that name (as `mjfriction run` takes it)
    beside = path.parent / info.scenario
    base = _base_scenario(beside if beside.is_file() else (shipped(info.scenario) or beside), overrides, set_tab,
                          fname, plugins)
    keys = [k for a in axes for k in a.names]
    try:
        for i, a in enumerate(axes):
            for k in a.names:
                if not base.knows(k):
                    raise ConfigError(f"axis[{i}].key", "a key of the base scenario (see `mjfriction schema`)"
                                      + close_names(k, [key for key, _ in flatten(base.resolved())]),
                                      got=k, has_got=True)
        for i, m in enumerate(info.metrics):  # a name the runs will not report would give an empty column
            names = metric_names(metric_base(m), base.contract)
            if names is not None and m not in names:
                raise ConfigError(f"sweep.metrics[{i}]", "a metric the runs of this plant report"
                                  + close_names(m, names) + ": "
                                  + (" or ".join(names) or "none (no such command or coordinate)"),
                                  got=m, has_got=True)
        for i, p in enumerate(plots):
            _check_plot(p, f"plot[{i}]", keys, info.metrics)
        salt = hashlib.sha1(json.dumps(base.resolved(), sort_keys=True, default=str).encode()).hexdigest()
        tasks = _tasks(info, axes, list(info.seeds) or [base.run.seed], salt)
        _check_windows(base, axes, tasks)
    except ConfigError as e:
        raise e.with_file(fname) from None
    sw = Sweep(path=fname, info=info, base=base, base_raw=base.raw, axes=axes, plots=plots, tasks=tasks,
               fingerprint="")  # the fingerprint hashes describe(), which needs the sweep
    fp = hashlib.sha1(json.dumps(sw.describe(), sort_keys=True, default=str).encode()).hexdigest()[:16]
    return dataclasses.replace(sw, fingerprint=fp, tasks=tasks[:limit] if limit else tasks, limit=limit,
                               axis_overrides=tuple(axes_override))


def _override_axes(axes: tuple[Axis, ...], given) -> tuple[Axis, ...]:
    """The axes with ``--axis KEY=v1,v2,...`` values in place of the file's (the axis keeps its key)."""
    out = list(axes)
    for text in given:
        key, sep, values = str(text).partition("=")
        key = key.strip()
        hit = [i for i, a in enumerate(out) if a.names == (key,)]
        if not sep or not hit:
            raise ConfigError("--axis", "KEY=v1,v2,... with KEY the dotted key of one of the sweep's axes ("
                              + ", ".join(k for a in axes for k in a.names) + ")", got=text, has_got=True,
                              file="command line")
        try:
            parsed = tomllib.loads(f"v = [{values}]")["v"]
        except tomllib.TOMLDecodeError as e:
            raise ConfigError("--axis", f"comma-separated TOML values after {key}= ({e})", got=text, has_got=True,
                              file="command line") from None
        if not parsed:
            raise ConfigError("--axis", f"at least one value for {key}", got=text, has_got=True, file="command line")
        try:
            out[hit[0]] = build(Axis, {"key": key, "values": parsed}, "--axis")
        except ConfigError as e:
            raise e.with_file("command line") from None
    return tuple(out)


def _refuse_swept_sets(axes: tuple[Axis, ...], overrides) -> None:
    """A ``--set`` of a key an axis sweeps would be silently overwritten by every run: refused, naming the axis."""
    for key, _ in parse_overrides(overrides):
        for i, a in enumerate(axes):
            for k in a.names:
                if key == k or key.startswith(k + ".") or k.startswith(key + "."):
                    raise ConfigError("--set", f"a key no axis sweeps ({k} is axis[{i}]'s: give its values with "
                                      f"--axis {k}=v1,v2,...)", got=key, has_got=True, file="command line")


def _sections(raw: dict, path: Path) -> tuple[SweepInfo, tuple[Axis, ...], tuple[PlotSpec, ...], dict]:
    """The sweep file's ``[sweep]``, ``[[axis]]``, ``[[plot]]`` and ``[set]`` tables, validated."""
    for k in raw:
        if k not in _SECTIONS:
            raise ConfigError(k, "one of the sections [sweep], [set], [[axis]], [[plot]]")
    if not isinstance(raw.get("sweep"), dict):
        raise ConfigError("sweep", "a [sweep] table naming the base scenario and the metrics")
    info = build(SweepInfo, raw["sweep"], "sweep")
    if not info.name:
        info = SweepInfo(**{**info.__dict__, "name": path.stem})
        check_name(info.name, "sweep.name (from the file's name)")
    axes_raw = raw.get("axis", [])
    if not isinstance(axes_raw, list) or not axes_raw or not all(isinstance(a, dict) for a in axes_raw):
        raise ConfigError("axis", "one or more [[axis]] tables")
    axes = tuple(build(Axis, a, f"axis[{i}]") for i, a in enumerate(axes_raw))
    keys = [k for a in axes for k in a.names]
    owner = [i for i, a in enumerate(axes) for _ in a.names]
    for j, k in enumerate(keys):
        if k in keys[:j]:
            raise ConfigError(f"axis[{owner[j]}].key", "a key not swept by another axis", got=k, has_got=True)
        if k == "run.seed":
            raise ConfigError(f"axis[{owner[j]}].key", "a key other than run.seed (use sweep.seeds)", got=k,
                              has_got=True)
    if any(a.random for a in axes) and info.samples < 1:
        raise ConfigError("sweep.samples", "the number of draws (>= 1) for the random axes")
    if info.samples and not any(a.random for a in axes):
        raise ConfigError("sweep.samples", "0 when no axis has sample = \"...\"", got=info.samples, has_got=True)
    set_tab = raw.get("set", {})
    if not isinstance(set_tab, dict):
        raise ConfigError("set", "a table of scenario keys and values")
    for key, _ in flatten(set_tab):
        if key.split(".")[0] not in _SWEEPABLE:
            raise ConfigError(f"set.{key}", "a key of " + ", ".join(_SWEEPABLE))
    plots_raw = raw.get("plot", [])
    if not isinstance(plots_raw, list) or not all(isinstance(p, dict) for p in plots_raw):
        raise ConfigError("plot", "[[plot]] tables")
    plots = tuple(build(PlotSpec, p, f"plot[{i}]") for i, p in enumerate(plots_raw))
    return info, axes, plots, set_tab


def _base_scenario(scen_path: Path, overrides, set_tab: dict, fname: str, plugins=()) -> Scenario:
    """The base scenario without its ``[study]``, ``--set`` then the sweep's ``[set]`` applied, validated (and
    compiled) once; an error names the scenario file, ``--set`` or the sweep's ``set.<key>``."""
    raw = read_toml(scen_path, "an existing scenario file (the sweep's sweep.scenario)")
    raw.pop("study", None)
    return scenario_from(with_plugins(raw, plugins), str(scen_path), [
        (parse_overrides(overrides), lambda e: e.with_file("--set")),
        (flatten(set_tab), lambda e: ConfigError(f"set.{e.key}", e.expected, got=e.got, has_got=e.has_got,
                                                 file=fname))])


_WINDOW_KEYS = ("run.duration", "analysis.tail", "analysis.rms_start", "analysis.rms_length")


def _check_windows(base: Scenario, axes: tuple[Axis, ...], tasks: tuple[Task, ...]) -> None:
    """Every run's analysis windows lie within it (:func:`~mjfriction.run.scenario.window_problem`), checked before
    the first run: an axis of the duration or of a window that leaves one outside is refused, naming it."""
    moving = [i for i, a in enumerate(axes) if set(a.names) & set(_WINDOW_KEYS)]
    if not moving:
        return
    given = "tail" in base.raw.get("analysis", {})
    for t in tasks:
        o = {k: v for k, v in t.overrides if k in _WINDOW_KEYS}
        an = dataclasses.replace(base.analysis, **{k.split(".", 1)[1]: float(v) for k, v in o.items()
                                                   if k.startswith("analysis.")})
        problem = window_problem(float(o.get("run.duration", base.run.duration)), an, given or "analysis.tail" in o)
        if problem:
            key, expected, value = problem
            raise ConfigError(f"axis[{moving[0]}]", f"axis values whose every run can hold its analysis windows: the "
                              f"run at {', '.join(f'{k} = {v:g}' for k, v in o.items())} has {key} = {value:g}; "
                              f"expected {expected}", got=axes[moving[0]].key, has_got=True)


def _tasks(info: SweepInfo, axes: tuple[Axis, ...], seeds: list[int], salt: str = "") -> tuple[Task, ...]:
    """One task per grid point (or random draw) and seed, in a fixed order, each with its run id (``salt``: the
    base scenario's digest, :func:`run_id`)."""
    n_runs = math.prod(len(a.values) if a.values else a.num for a in axes if not a.random) \
        * max(info.samples, 1) * len(seeds)
    if n_runs > info.max_runs:
        raise ConfigError("sweep.max_runs", f"a sweep of at most sweep.max_runs = {info.max_runs} runs (this one has "
                          f"{n_runs}; raise sweep.max_runs to run it)", got=n_runs, has_got=True)
    grid_axes = [a for a in axes if not a.random]
    rand_axes = [a for a in axes if a.random]
    rng = np.random.default_rng(info.sample_seed)
    draws = [{a.key: a.draw(rng) for a in rand_axes} for _ in range(max(info.samples, 1 if not rand_axes else 0))]
    points = []
    for combo in itertools.product(*[a.grid() for a in grid_axes]):
        g = {id(a): v for a, v in zip(grid_axes, combo, strict=True)}
        for d in draws:
            points.append(tuple(kv for a in axes for kv in a.assign(g[id(a)] if id(a) in g else d[a.key])))
    n = len(points) * len(seeds)
    for i, r in enumerate(info.log_runs):
        if not 0 <= r < n:
            raise ConfigError(f"sweep.log_runs[{i}]", f"a run index in 0..{n - 1}", got=r, has_got=True)
    log_all = info.logs == "all" or (info.logs == "auto" and n <= AUTO_LOG_LIMIT)
    tasks, seen = [], set()
    for p in points:
        for s in seeds:
            rid = run_id(p, s, salt)
            if rid in seen:
                raise ConfigError("axis", "distinct runs (two axis points coincide)", got=dict(p), has_got=True)
            seen.add(rid)
            idx = len(tasks)
            tasks.append(Task(index=idx, run_id=rid, overrides=p, seed=s, log=log_all or idx in info.log_runs))
    return tuple(tasks)


def _check_plot(p: PlotSpec, prefix: str, keys: list[str], metrics: tuple[str, ...]) -> None:
    if p.x not in keys:
        raise ConfigError(f"{prefix}.x", "an axis key: " + ", ".join(keys), got=p.x, has_got=True)
    if p.metric not in metrics:
        raise ConfigError(f"{prefix}.metric", "a collected metric: " + ", ".join(metrics), got=p.metric, has_got=True)
    if p.kind == "map":
        if p.y not in keys or p.y == p.x:
            raise ConfigError(f"{prefix}.y", "an axis key other than x: " + ", ".join(keys), got=p.y, has_got=True)
    if p.group and (p.group not in keys or p.group == p.x):
        raise ConfigError(f"{prefix}.group", "an axis key other than x", got=p.group, has_got=True)
    if p.metric == "regime" and p.kind == "line":
        raise ConfigError(f"{prefix}.metric", "a numeric metric for a line plot", got=p.metric, has_got=True)

