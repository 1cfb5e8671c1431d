"""An identified model of the bench: a friction law and the servo (its actuator description and constants), read
and written as ``params.json``; BAM's published files (``m1.json`` ... ``m6.json`` of any actuator) read as the
same thing.

``params.json`` (``schema_version`` 2)::

    {"schema_version": 2,
     "model": "m1",                               # BAM's model name, or the law's scenario name
     "actuator": "sts3215",                       # the actuator description (a shipped name, or a file)
     "friction": {"law": "extended", ...},        # a scenario's [friction] table, as it is
     "plant": {"kt": ..., "R": ..., ...},         # every firmware and motor constant the description's mode uses
     "units": {"friction.friction_base": "N·m", "plant.kt": "N·m/A", ...},
     "training": {"logs": [...names...], "mae": 0.0331, "evaluations": 1000, ...},
     "source": "mjfriction identify fit ..."}

A constant the ``plant`` table leaves out takes the description's value; ``vin`` and ``damping`` there override
every log's (left out, each log's own). A key the firmware does not use, or that is no constant, is refused.
``schema_version`` 1 files (before the actuator descriptions) are the STS3215's, written when the bench's
``q_offset`` had the opposite sign: they are read with ``q_offset`` negated, the same physics.

A BAM file (``kt``, ``R``, ``armature``, ``q_offset``, ``error_gain_ratio``, ``max_velocity``, ``ratio``,
``max_torque``, the friction terms of its ``model``, ``model``, ``actuator``) maps onto the same tables: its
``actuator`` names the description (:data:`BAM_KEYS` maps BAM's names; ``max_velocity`` is the goal-rate limit),
its model the preset of :class:`~mjfriction.friction.extended.ExtendedFriction`; a constant it leaves out takes
the description's value (BAM's starting value, as BAM's loader keeps it). Any other field is refused, naming it.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..actuators.description import SETTINGS, Description, find
from ..errors import ConfigError
from ..friction import FrictionLaw, make_law
from ..friction.extended import MODELS, ExtendedFriction
from ..params import as_dict, check_field, describe
from ..plants.servo_pendulum import ServoPendulumParams
from .bench import Actuator
from .logs import finite_number

__all__ = ["BenchModel", "read_model", "write_model", "plant_keys", "BAM_KEYS", "SCHEMA_VERSION"]

SCHEMA_VERSION = 2
BAM_KEYS = {"kt": "kt", "R": "R", "armature": "armature", "q_offset": "q_offset",
            "error_gain_ratio": "error_gain_ratio", "max_velocity": "goal_rate", "ratio": "torque_ratio",
            "max_torque": "max_torque"}
"""A BAM file's actuator fields and the constants they set (``bam/*/actuator.py``: ``max_velocity`` is the
STS3215's goal-rate limit, ``ratio`` the Unitree's factor on its P term)."""

_OVERRIDES = ("vin", "damping")  # absent: each log's own
_NOT_IN_FILE = ("kp", "encoder_counts")  # each log's kp; the encoder is the description's


def plant_keys(mode: str) -> tuple[str, ...]:
    """The constants of a ``mode`` firmware a ``plant`` table holds."""
    return tuple(k for k in SETTINGS if mode in SETTINGS[k][2] and k not in _NOT_IN_FILE)


@dataclass(frozen=True)
class BenchModel:
    """A law and the servo's constants (and where they came from)."""

    model: str
    law: FrictionLaw
    actuator: Actuator
    source: str = ""
    training: dict = field(default_factory=dict)

    def friction_table(self) -> dict:
        """The friction law as a params file's ``friction`` table."""
        return {"law": self.law.name, **{k: v for k, v in as_dict(self.law).items()}}

    def plant_table(self) -> dict:
        """The bench's constants as a params file's ``plant`` table."""
        return {k: getattr(self.actuator, k) for k in plant_keys(self.actuator.mode)
                if k not in _OVERRIDES or getattr(self.actuator, k) is not None}


def write_model(path: str | Path, m: BenchModel) -> Path:
    """Write ``params.json`` (see the module docstring)."""
    plant = m.plant_table()
    units = {**{f"friction.{r['name']}": r["unit"] for r in describe(type(m.law))},
             **{f"plant.{k}": SETTINGS[k][0] for k in plant}}
    doc = {"schema_version": SCHEMA_VERSION, "model": m.model, "actuator": m.actuator.file or m.actuator.name,
           "friction": m.friction_table(), "plant": plant, "units": units, "training": m.training,
           "source": m.source}
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    tmp.replace(p)  # never half-written
    return p


def _actuator(d: Description, table: dict, file: str, prefix: str, names: dict[str, str] | None = None) -> Actuator:
    """``d``'s actuator with the constants of ``table`` (its keys renamed by ``names``); a key that is no
    constant of ``d``'s firmware is refused."""
    kw = {}
    for k, v in table.items():
        const = names.get(k, k) if names is not None else k
        if not (const in SETTINGS and d.uses(const) and const not in _NOT_IN_FILE):
            raise ConfigError(f"{prefix}{k}", f"a constant of the {d.name} firmware ({d.mode}: "
                              f"{', '.join(plant_keys(d.mode))})", file=file)
        kw[const] = finite_number(v, file, f"{prefix}{k}")
        try:  # the bench's declared range (an armature < 0, a max_duty above 1, R = 0 are refused)
            check_field(ServoPendulumParams, const, kw[const], f"{prefix}{k}")
        except ConfigError as e:
            raise e.with_file(file) from None
    return d.actuator(**kw)


def _description(name, override: Description | None, file: str) -> Description:
    if override is not None:
        return override
    if not isinstance(name, str):
        raise ConfigError("actuator", "the actuator's name (or give --actuator NAME|FILE)", got=name,
                          has_got=name is not None, file=file)
    return find(name, key="actuator", file=file)


def read_model(path: str | Path, actuator: Description | None = None) -> BenchModel:
    """A ``params.json`` of ours, or one of BAM's published parameter files, as a bench model.

    Parameters
    ----------
    path
        The file; every field is read, or the file is refused naming the field (a ConfigError).
    actuator
        An actuator description in place of the one the file names (``--actuator``).
    """
    p = Path(path)
    file = str(p)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError("", "an existing parameter file (params.json, or BAM's m1.json ... m6.json)",
                          file=file) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ConfigError("", f"a JSON parameter file ({e})", file=file) from None
    if not isinstance(doc, dict):
        raise ConfigError("", "a JSON object", file=file)
    if "schema_version" in doc:
        version = doc["schema_version"]
        if version not in (1, SCHEMA_VERSION):
            raise ConfigError("schema_version", f"1 or {SCHEMA_VERSION}", got=version, has_got=True, file=file)
        allowed = ("schema_version", "model", "actuator", "friction", "plant", "units", "training", "source")
        for key in doc:
            if key not in allowed or (version == 1 and key == "actuator"):
                raise ConfigError(key, "a key of params.json (" + ", ".join(allowed) + ")", file=file)
        for key in ("model", "friction", "plant") + (("actuator",) if version == SCHEMA_VERSION else ()):
            if key not in doc:
                raise ConfigError(key, "a key of params.json (model, actuator, friction, plant)", file=file)
        try:
            law = make_law(doc["friction"], "friction")
        except ConfigError as e:
            raise e.with_file(file) from None
        missing = [f.name for f in dataclasses.fields(law) if f.name not in doc["friction"]]
        if missing:  # a fit gives every parameter of its law: a default would be another servo's value
            raise ConfigError(f"friction.{missing[0]}", f"every parameter of the law '{law.name}' (a fit's file "
                              "gives them all; a default would be no measured value)", file=file)
        if not isinstance(doc["plant"], dict):
            raise ConfigError("plant", "a table of the servo's constants", file=file)
        plant = dict(doc["plant"])
        if version == 1:  # the STS3215 bench of schema 1, whose gravity saw q - q_offset
            d = _description("sts3215", actuator, file)
            if "q_offset" in plant:
                plant["q_offset"] = -finite_number(plant["q_offset"], file, "plant.q_offset")
        else:
            d = _description(doc["actuator"], actuator, file)
        return BenchModel(model=str(doc["model"]), law=law, actuator=_actuator(d, plant, file, "plant."),
                          source=str(doc.get("source", "")), training=dict(doc.get("training", {})))
    model = doc.get("model")
    if model not in MODELS:
        raise ConfigError("model", "BAM's m1 ... m6 (or a params.json with schema_version)", got=model,
                          has_got="model" in doc, file=file)
    d = _description(doc.get("actuator"), actuator, file)
    terms = MODELS[model]
    for k in doc:  # an unknown field first: a misspelt key is named as it is written, with what it may mean
        if k not in terms and k not in BAM_KEYS and k not in ("model", "actuator"):
            close = difflib.get_close_matches(k, [*terms, *BAM_KEYS], n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ConfigError(k, f"a field of BAM's {model} ({', '.join(terms)}) or of its actuator "
                              f"({', '.join(BAM_KEYS)}){hint}", file=file)
    missing = [k for k in terms if k not in doc]
    if missing:
        raise ConfigError(missing[0], f"a parameter of BAM's {model}", file=file)
    try:  # through the law's declared limits, as a scenario's [friction] table
        law = make_law({"law": ExtendedFriction.name, **{k: doc[k] for k in terms},
                        "directional": model in ("m5", "m6")}, "")
    except ConfigError as e:
        raise e.with_file(file) from None
    if d.bam_parameters is not None:  # BAM's loader skips a field its actuator has no parameter for: not silently
        reads = [k for k in BAM_KEYS if BAM_KEYS[k] in d.bam_parameters]
        for k in doc:
            if k in BAM_KEYS and k not in reads:
                raise ConfigError(k, f"a field BAM's {d.title} reads ({', '.join(reads)}): BAM's loader skips "
                                  f"'{k}' for this actuator, so the file's model in BAM has none", file=file)
    act = _actuator(d, {k: v for k, v in doc.items() if k in BAM_KEYS}, file, "", names=BAM_KEYS)
    return BenchModel(model=model, law=law, actuator=act,
                      source=f"BAM published file {p.name} (actuator {doc.get('actuator', '?')})")

