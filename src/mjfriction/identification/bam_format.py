"""Our identified models in BAM's parameter-file format, so that BAM's own simulator can score them.

:func:`to_bam` is the inverse of :func:`mjfriction.identification.model.read_model` on a BAM file: the friction
terms of the BAM model (M1-M6, :data:`~mjfriction.friction.extended.MODELS`), the motor constants, and the
firmware constants BAM's actuator fits (``max_velocity`` = our ``goal_rate``, ``error_gain_ratio``; the Go1's
``ratio`` and ``max_torque``: :data:`.model.BAM_KEYS`). A constant that BAM's actuator holds fixed (the error
gain, the duty limit, the supply) is not written; a model whose fixed constants differ from the description's
would be scored in BAM's simulator at BAM's values, so it is refused. Reading the file back with
:func:`read_model` gives the same model (tested).
"""

from __future__ import annotations

import json
from pathlib import Path

from ..actuators.description import find
from ..errors import ConfigError
from ..friction.extended import MODELS, ExtendedFriction
from .model import BAM_KEYS, BenchModel

__all__ = ["to_bam", "write_bam", "BAM_FITTED"]

BAM_FITTED = {"sts3215": ("kt", "R", "armature", "q_offset", "error_gain_ratio", "max_velocity"),
              "unitree_go1": ("armature", "q_offset", "ratio", "max_torque")}
"""The actuator constants BAM's model of each actuator carries (``initialize`` in ``bam/*/actuator.py``, and
``Model.q_offset``); the others carry kt, R, armature and q_offset."""
_DEFAULT_FITTED = ("kt", "R", "armature", "q_offset")


def to_bam(m: BenchModel) -> dict:
    """BAM's parameter dict of ``m`` (an M1-M6 model of a shipped actuator)."""
    if m.model not in MODELS or not isinstance(m.law, ExtendedFriction):
        raise ConfigError("model", "one of BAM's m1 ... m6 (BAM has no other law)", got=m.model, has_got=True)
    d = find(m.actuator.name, key="actuator")
    if m.actuator.file:
        raise ConfigError("actuator", "a shipped actuator of BAM's table", got=m.actuator.file, has_got=True)
    fields = BAM_FITTED.get(d.name, _DEFAULT_FITTED)
    fitted = {BAM_KEYS[f] for f in fields}
    for k, v in d.values.items():
        if k not in fitted and k not in ("kp", "vin", "damping") and getattr(m.actuator, k) != v:
            raise ConfigError(f"plant.{k}", f"BAM's fixed value for {d.name}, {v!r} (BAM cannot set it)",
                              got=getattr(m.actuator, k), has_got=True)
    if m.actuator.vin is not None or m.actuator.damping is not None:
        raise ConfigError("plant.vin", "each log's own supply and damping (BAM takes them from the log)")
    doc = {k: float(getattr(m.law, k)) for k in MODELS[m.model]}
    for bam in fields:
        doc[bam] = float(getattr(m.actuator, BAM_KEYS[bam]))
    doc.update(model=m.model, actuator=d.name)
    return doc


def write_bam(path: str | Path, m: BenchModel) -> Path:
    """Write :func:`to_bam` of ``m`` as a JSON file BAM's ``load_model`` reads."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(to_bam(m), indent=2) + "\n", encoding="utf-8")
    return p
