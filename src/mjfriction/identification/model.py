"""An identified model of the bench: a friction law and the servo's constants, read and written as
``params.json``; BAM's published files (``published/m1.json`` ...) read as the same thing.

``params.json`` (``schema_version`` 1)::

    {"schema_version": 1,
     "model": "m1",                               # BAM's model name, or the law's scenario name
     "friction": {"law": "extended", ...},        # a scenario's [friction] table, as it is
     "plant": {"kt": ..., "R": ..., ...},         # the servo_pendulum plant's identified parameters
     "units": {"friction.friction_base": "N·m", "plant.kt": "N·m/A", ...},
     "training": {"logs": [...names...], "mae": 0.0331, "evaluations": 1000, ...},
     "source": "mjfriction identify fit ..."}

The ``friction`` and ``plant`` tables go into a scenario of the ``servo_pendulum`` model as they are (with
each log's mass, length, kp and vin). A BAM file (keys ``kt``, ``R``, ``armature``, ``q_offset``, the
friction terms, ``model``, ``actuator``) maps onto the same two tables: its model names the preset of
:class:`~mjfriction.friction.extended.ExtendedFriction` (:data:`~mjfriction.friction.extended.MODELS`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError
from ..friction import FrictionLaw, make_law
from ..friction.extended import MODELS, ExtendedFriction
from ..params import as_dict, describe
from ..plants.servo_pendulum import ServoPendulumParams
from .bench import Actuator

__all__ = ["BenchModel", "read_model", "write_model", "ACTUATOR_KEYS", "SCHEMA_VERSION"]

SCHEMA_VERSION = 1
ACTUATOR_KEYS = ("kt", "R", "armature", "q_offset", "error_gain_ratio", "error_gain", "max_duty")
"""The plant parameters a model identifies or fixes (the others come from each log)."""


@dataclass(frozen=True)
class BenchModel:
    """A law and the servo's constants (and where they came from)."""

    model: str
    law: FrictionLaw
    actuator: Actuator
    source: str = ""
    training: dict = field(default_factory=dict)

    def friction_table(self) -> dict:
        return {"law": self.law.name, **{k: v for k, v in as_dict(self.law).items()}}

    def plant_table(self) -> dict:
        return {k: getattr(self.actuator, k) for k in ACTUATOR_KEYS}


def _units() -> dict[str, str]:
    plant = {r["name"]: r["unit"] for r in describe(ServoPendulumParams)}
    return {f"plant.{k}": plant[k] for k in ACTUATOR_KEYS}


def write_model(path: str | Path, m: BenchModel) -> Path:
    """Write ``params.json`` (see the module docstring)."""
    units = {**{f"friction.{r['name']}": r["unit"] for r in describe(type(m.law))}, **_units()}
    doc = {"schema_version": SCHEMA_VERSION, "model": m.model, "friction": m.friction_table(),
           "plant": m.plant_table(), "units": units, "training": m.training, "source": m.source}
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    tmp.replace(p)  # never half-written
    return p


def _actuator(table: dict, file: str, prefix: str) -> Actuator:
    kw = {}
    for k in ACTUATOR_KEYS:
        if k in table:
            v = table[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ConfigError(f"{prefix}{k}", "a number", got=v, has_got=True, file=file)
            kw[k] = float(v)
    for k in ("kt", "R"):
        if k not in kw:
            raise ConfigError(f"{prefix}{k}", "the servo's identified value", file=file)
    return Actuator(**kw)


def read_model(path: str | Path) -> BenchModel:
    """A ``params.json`` of ours, or one of BAM's published parameter files."""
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
        if doc["schema_version"] != SCHEMA_VERSION:
            raise ConfigError("schema_version", f"{SCHEMA_VERSION}", got=doc["schema_version"], has_got=True,
                              file=file)
        for key in ("model", "friction", "plant"):
            if key not in doc:
                raise ConfigError(key, "a key of params.json (model, friction, plant)", file=file)
        try:
            law = make_law(doc["friction"], "friction")
        except ConfigError as e:
            raise e.with_file(file) from None
        return BenchModel(model=str(doc["model"]), law=law, actuator=_actuator(doc["plant"], file, "plant."),
                          source=str(doc.get("source", "")), training=dict(doc.get("training", {})))
    model = doc.get("model")
    if model not in MODELS:
        raise ConfigError("model", "BAM's m1 ... m6 (or a params.json with schema_version)", got=model,
                          has_got="model" in doc, file=file)
    missing = [k for k in MODELS[model] if k not in doc]
    if missing:
        raise ConfigError(missing[0], f"a parameter of BAM's {model}", file=file)
    try:
        law = ExtendedFriction(**{k: float(doc[k]) for k in MODELS[model]}, directional=model in ("m5", "m6"))
    except (TypeError, ValueError) as e:
        raise ConfigError(MODELS[model][0], f"numbers ({e})", file=file) from None
    return BenchModel(model=model, law=law, actuator=_actuator(doc, file, ""),
                      source=f"BAM published file {p.name} (actuator {doc.get('actuator', '?')})")
