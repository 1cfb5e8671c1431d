"""An actuator description: one servo's firmware and motor as data, read from a TOML file.

The servo bench (:mod:`mjfriction.plants.servo_pendulum`) is "a servo, any description, on a pendulum". A
description says which firmware loop the servo runs (``firmware.mode``), the constants of that loop with their
units (the error gain per rad and per unit of kp, the duty limit, the goal-rate limiter, the supply, the
current limit, the PD damping, the command latency), the encoder's resolution, the motor's starting constants
(those a parameter file without them takes, as BAM does) and the search ranges of everything a fit may free.
Every value names its source in ``[sources]`` (a loader check: a value without a source is refused).

The shipped descriptions are the files of ``models/servo_pendulum/actuators/`` (:func:`shipped`); a user's servo
is a file of its own, given by path wherever a name is taken (``--actuator FILE.toml``). The format is
documented in ``docs/your-own-servo.md``; :data:`SETTINGS` lists every key with its unit.

Firmware modes (:data:`MODES`; the equations are :mod:`.firmware`'s):

* ``voltage``: duty ``d = clip(kp * error_gain * error_gain_ratio * (g - q), -max_duty, max_duty)`` of the supply,
  an optional current limit as a duty window (BAM ``VoltageControlledActuator``);
* ``current_pd``: ``I = clip(kp (g - q) - damping sqrt(kp) dq, +-max_current)``, torque ``kt I`` within the
  supply's back-EMF bounds (BAM ``ErobActuator``);
* ``torque_pd``: ``tau = clip(kp torque_ratio (g - q) - damping dq, +-max_torque)`` (BAM ``UnitreeGo1Actuator``).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .. import registry
from ..errors import ConfigError
from ..paths import models_dir
from .actuator import Actuator

__all__ = ["Description", "MODES", "SETTINGS", "load_description", "shipped", "find", "known_names",
           "descriptions_dir"]

MODES = ("voltage", "current_pd", "torque_pd")
"""The firmware loops the bench runs (see the module docstring)."""

SETTINGS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    # name: (unit, meaning, modes that use it)
    "vin": ("V", "supply voltage (voltage mode: a log's own, or a params file's; current_pd: the maximum voltage; "
            "an exported servo's supply)", ("voltage", "current_pd")),
    "kp": ("1", "firmware P gain where a log declares none (voltage: firmware units; current_pd: A/rad; "
           "torque_pd: N·m/rad)", MODES),
    "error_gain": ("1/rad", "duty cycle per rad of error and per unit of kp", ("voltage",)),
    "error_gain_ratio": ("1", "identified factor on error_gain", ("voltage",)),
    "max_duty": ("1", "duty-cycle limit", ("voltage",)),
    "goal_rate": ("rad/s", "goal-rate limit of the firmware (0: none)", MODES),
    "current_limit": ("A", "firmware current limit as a duty window (0: none)", ("voltage",)),
    "damping": ("A^0.5·s/rad^0.5 or N·m·s/rad", "PD loop's damping (a log's damping overrides)",
                ("current_pd", "torque_pd")),
    "max_current": ("A", "current limit of the PD loop", ("current_pd",)),
    "max_torque": ("N·m", "torque limit of the PD loop", ("torque_pd",)),
    "torque_ratio": ("1", "identified factor on the P term", ("torque_pd",)),
    "encoder_counts": ("1/turn", "encoder resolution (0: not known)", MODES),
    "latency": ("s", "command latency: the goal reaches the loop this long after it was sent (a whole number of "
                "samples)", MODES),
    "kt": ("N·m/A", "torque constant", ("voltage", "current_pd")),
    "R": ("ohm", "winding resistance", ("voltage", "current_pd")),
    "armature": ("kg·m²", "rotor inertia reflected to the shaft", MODES),
    "q_offset": ("rad", "rest-direction offset of the arm (gravity sees q + q_offset, BAM's Simulator)", MODES),
}
"""Every constant a description, a parameter file and ``--start`` may set: unit, meaning, the modes using it."""

_FIRMWARE = ("mode", "vin", "kp", "error_gain", "max_duty", "goal_rate", "current_limit", "damping", "max_current",
             "max_torque", "encoder_counts", "latency")
_MOTOR = ("kt", "R", "armature", "q_offset", "error_gain_ratio", "torque_ratio")
_DERIVATION = ("counts_per_turn", "kp_divisor", "pwm_full_scale")
_TOP = ("name", "title", "family", "aliases", "source", "firmware", "derivation", "motor", "search", "fit", "sources")
_NONNEGATIVE = ("vin", "kp", "error_gain", "max_duty", "goal_rate", "current_limit", "damping", "max_current",
                "max_torque", "encoder_counts", "latency", "kt", "R", "armature", "error_gain_ratio", "torque_ratio")


@dataclass(frozen=True)
class Description:
    """One actuator: its firmware loop, constants, search ranges and sources (see the module docstring)."""

    name: str
    title: str
    family: str
    mode: str
    values: dict[str, float]  # every constant of SETTINGS the mode uses, at its description value
    search: dict[str, tuple[float, float]]  # plant constant -> (low, high) a fit may search
    friction_search: dict[str, tuple[float, float]]  # law parameter -> (low, high), overriding the law's ranges
    free: tuple[str, ...]  # the plant constants a fit frees by default
    sources: dict[str, str]
    source: str
    aliases: tuple[str, ...] = ()
    path: str = ""
    derivation: dict[str, float] = field(default_factory=dict)
    bam_parameters: tuple[str, ...] | None = None  # the constants BAM's actuator class reads from a BAM file

    @property
    def names(self) -> tuple[str, ...]:
        return (self.name, *self.aliases)

    def source_of(self, key: str) -> str:
        """Where the description's value of the constant ``key`` comes from."""
        return self.sources[f"{'motor' if key in _MOTOR else 'firmware'}.{key}"]

    def uses(self, key: str) -> bool:
        """Whether this firmware uses the constant ``key``."""
        return key in SETTINGS and self.mode in SETTINGS[key][2]

    def actuator(self, **overrides):
        """The bench's :class:`~mjfriction.actuators.actuator.Actuator` at this description's values, with
        ``overrides`` (constants this firmware does not use are refused)."""
        bad = [k for k in overrides if k not in ("ff_coulomb", "ff_viscous") and not self.uses(k)]
        if bad:
            raise ConfigError(bad[0], f"a constant of the {self.name} firmware ({self.mode}: "
                              f"{', '.join(k for k in SETTINGS if self.uses(k))})", file=self.path or None)
        kw = {k: v for k, v in self.values.items() if k not in ("kp", "vin", "damping")}
        kw["default_vin"] = self.values.get("vin")
        kw["default_damping"] = self.values.get("damping", 0.0)
        if self.path and Path(self.path).resolve().parent != descriptions_dir().resolve():
            kw["file"] = str(Path(self.path).resolve())
        kw.update(overrides)
        return Actuator(name=self.name, mode=self.mode, **kw)


def _num(doc: dict, key: str, file: str, prefix: str) -> float:
    v = doc[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(f"{prefix}{key}", "a finite number", got=v, has_got=True, file=file)
    if key in _NONNEGATIVE and v < 0:
        raise ConfigError(f"{prefix}{key}", "a number >= 0", got=v, has_got=True, file=file)
    return float(v)


def _range(v, key: str, file: str) -> tuple[float, float]:
    if (not isinstance(v, list) or len(v) != 2 or any(isinstance(x, bool) or not isinstance(x, (int, float))
                                                     for x in v) or not v[0] < v[1]):
        raise ConfigError(key, "a range [low, high] of two numbers, low < high", got=v, has_got=True, file=file)
    return float(v[0]), float(v[1])


def load_description(path: str | Path) -> Description:
    """Read and check a description file (see the module docstring); a bad file raises ConfigError naming the
    file and the key."""
    p = Path(path)
    file = str(p)
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError("", "an existing actuator description (.toml)", file=file) from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise ConfigError("", f"a TOML actuator description ({e})", file=file) from None
    for k in doc:
        if k not in _TOP:
            raise ConfigError(k, "a key of an actuator description (" + ", ".join(_TOP) + ")", file=file)
    for k in ("name", "firmware", "motor", "search", "sources"):
        if k not in doc:
            raise ConfigError(k, "a key of every actuator description", file=file)
    name = doc["name"]
    if not isinstance(name, str) or not name or not all(c.isalnum() or c in "_-." for c in name):
        raise ConfigError("name", "a name of letters, digits, '_', '-' or '.'", got=name, has_got=True, file=file)
    fw, motor = doc["firmware"], doc["motor"]
    mode = fw.get("mode")
    if mode not in MODES:
        raise ConfigError("firmware.mode", "one of " + ", ".join(MODES), got=mode, has_got="mode" in fw, file=file)
    values: dict[str, float] = {}
    for table, allowed, prefix in ((fw, _FIRMWARE, "firmware."), (motor, _MOTOR, "motor.")):
        for k in table:
            if k not in allowed:
                raise ConfigError(f"{prefix}{k}", f"a key of [{prefix[:-1]}] (" + ", ".join(allowed) + ")", file=file)
            if k == "mode":
                continue
            if not (k in SETTINGS and mode in SETTINGS[k][2]):
                raise ConfigError(f"{prefix}{k}", f"a constant the {mode} firmware uses", file=file)
            values[k] = _num(table, k, file, prefix)
    for k in SETTINGS:
        if mode in SETTINGS[k][2] and k not in values:
            where = "motor" if k in _MOTOR else "firmware"
            raise ConfigError(f"{where}.{k}", f"the {mode} firmware's {SETTINGS[k][1]} ({SETTINGS[k][0]})", file=file)
    if mode == "voltage" and not 0 < values["max_duty"] <= 1:
        raise ConfigError("firmware.max_duty", "a duty-cycle limit in (0, 1]", got=values["max_duty"], has_got=True,
                          file=file)
    derivation = {}
    if "derivation" in doc:
        der = doc["derivation"]
        for k in der:
            if k not in _DERIVATION:
                raise ConfigError(f"derivation.{k}", "one of " + ", ".join(_DERIVATION), file=file)
        for k in _DERIVATION:
            if k not in der:
                raise ConfigError(f"derivation.{k}", "a factor of the error gain's derivation", file=file)
            derivation[k] = _num(der, k, file, "derivation.")
        derived = derivation["counts_per_turn"] / (2 * math.pi) / (derivation["kp_divisor"]
                                                                   * derivation["pwm_full_scale"])
        if mode != "voltage" or abs(derived - values["error_gain"]) > 1e-9 * derived:
            raise ConfigError("firmware.error_gain", f"the value [derivation] gives, (counts_per_turn / 2 pi) / "
                              f"(kp_divisor * pwm_full_scale) = {derived!r}", got=values.get("error_gain"),
                              has_got=True, file=file)
    search, friction_search = {}, {}
    for k, v in doc["search"].items():
        if k == "friction":
            if not isinstance(v, dict):
                raise ConfigError("search.friction", "a table of law parameter ranges", file=file)
            friction_search = {n: _range(r, f"search.friction.{n}", file) for n, r in v.items()}
            continue
        if k == "kp" or not (k in SETTINGS and mode in SETTINGS[k][2]):
            raise ConfigError(f"search.{k}", f"a constant the {mode} firmware uses", file=file)
        search[k] = _range(v, f"search.{k}", file)
    fit = doc.get("fit", {})
    free = fit.get("free", [k for k in ("kt", "R", "armature", "q_offset") if k in search])
    if not isinstance(free, list) or not all(isinstance(f, str) for f in free):
        raise ConfigError("fit.free", "a list of constant names", got=free, has_got=True, file=file)
    for f in free:
        if f not in search:
            raise ConfigError("fit.free", f"constants with a [search] range ({', '.join(search)})", got=f,
                              has_got=True, file=file)
    bam = fit.get("bam_parameters")
    if bam is not None:
        if not isinstance(bam, list) or not all(isinstance(f, str) and f in SETTINGS and mode in SETTINGS[f][2]
                                                for f in bam):
            raise ConfigError("fit.bam_parameters", f"a list of constants the {mode} firmware uses (those BAM's "
                              "actuator class has as parameters)", got=bam, has_got=True, file=file)
        bam = tuple(bam)
    sources = doc["sources"]
    if not isinstance(sources, dict) or not all(isinstance(v, str) and v for v in sources.values()):
        raise ConfigError("sources", "a table of non-empty strings", file=file)
    needed = [f"{'motor' if k in _MOTOR else 'firmware'}.{k}" for k in values] + ["firmware.mode"]  # source_of's
    needed += [f"search.{k}" for k in search] + [f"derivation.{k}" for k in derivation]
    needed += ["search.friction"] if friction_search else []
    needed += ["fit.bam_parameters"] if bam is not None else []
    for key in needed:
        if key not in sources:
            raise ConfigError(f"sources.\"{key}\"", "where the value comes from (a paper, a manual, a measurement, "
                              "or 'assumed: why')", file=file)
    aliases = doc.get("aliases", [])
    if not isinstance(aliases, list) or not all(isinstance(a, str) for a in aliases):
        raise ConfigError("aliases", "a list of names", got=aliases, has_got=True, file=file)
    return Description(name=name, title=str(doc.get("title", name)), family=str(doc.get("family", "")), mode=mode,
                       values=values, search=search, friction_search=friction_search, free=tuple(free),
                       sources=dict(sources), source=str(doc.get("source", "")), aliases=tuple(aliases), path=file,
                       derivation=derivation, bam_parameters=bam)


def descriptions_dir() -> Path:
    """The folder of the shipped descriptions (``models/servo_pendulum/actuators``)."""
    return models_dir() / "servo_pendulum" / "actuators"


def shipped() -> dict[str, Description]:
    """The shipped descriptions by name (the files of :func:`descriptions_dir`, registered when this package is
    imported)."""
    home = descriptions_dir().resolve()
    return {n: d for n, d in registry.actuators.items()
            if n == d.name and d.path and Path(d.path).resolve().parent == home}


def known() -> dict[str, Description]:
    """Every description by name (aliases not repeated): the shipped ones and those registered
    (``actuators.register`` of :mod:`mjfriction.plugins`, or an installed package's entry point in the group
    ``mjfriction.actuators``: a Description or a file path)."""
    registry.actuators.names()  # every plugin that may have some loaded
    return {n: d for n, d in registry.actuators.items() if n == d.name}


def _as_description(part):
    """A description, or the description a path names (what ``actuators.register`` takes)."""
    return load_description(part) if isinstance(part, (str, Path)) else part


registry.actuators.read = _as_description


def register_shipped() -> None:
    """Register the shipped descriptions, each file's ``name`` its file's (this package's ``__init__`` calls it
    once)."""
    for p in sorted(descriptions_dir().glob("*.toml")):
        d = load_description(p)
        if p.stem != d.name:
            raise ConfigError("name", f"the file's name ({p.stem})", got=d.name, has_got=True, file=str(p))
        registry.actuators.register(d)


def known_names() -> str:
    """The names :func:`find` takes, for messages."""
    return ", ".join(known())


def _normal(name: str) -> str:
    """A name as matched: case, '-' and '_' ignored (a log's "MX-64" is mx64)."""
    return name.lower().replace("-", "").replace("_", "")


def same_name(name: str, d: Description) -> bool:
    """Whether ``name`` names ``d`` (its name or an alias, as :func:`find` matches)."""
    return _normal(name) in {_normal(n) for n in d.names}


def find(name_or_file: str, key: str = "--actuator", file: str | None = None) -> Description:
    """A shipped description by its name or an alias (case, '-' and '_' ignored), or a description file (a path
    ending ``.toml``); an unknown
    name raises ConfigError listing the known ones and how to add one."""
    s = str(name_or_file)
    if s.endswith(".toml") or "/" in s:
        return load_description(s)
    for d in known().values():
        if same_name(s, d):
            return d
    raise ConfigError(key, f"a shipped actuator ({known_names()}) or a description file FILE.toml of your own "
                      "(docs/your-own-servo.md; `mjfriction identify actuators` lists them)", got=s, has_got=True,
                      file=file)
