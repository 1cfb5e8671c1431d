"""The scenario schema and the plant contracts as Markdown, generated from the declarations.

The README's "Scenario schema" section is :func:`schema_text` and its "Plant
contracts" section is :func:`contracts_text`; a test keeps them equal.
"""

from __future__ import annotations

from .. import registry
from ..analysis.metrics import METRICS, families
from ..analysis.settings import AnalysisSettings
from ..params import schema_markdown
from ..paths import model_xml, models_dir
from ..plants import MjcfParams, MjcfPlant
from ..run.loop import LoopSettings
from ..run.references import REFERENCES
from ..run.scenario import FrictionOptions, Outputs, ScenarioInfo, Study
from ..run.sensors import SensorParams

__all__ = ["schema_text", "contracts_text", "metrics_text"]


_PARTS = ("laws", "plants", "controllers", "observers")


def _shipped(obj) -> bool:
    """Whether a registered part ships with the testbed (the generated pages describe those: a user's plugin,
    registered in the same process, is not part of them)."""
    return obj is None or getattr(obj, "__module__", "").startswith("mjfriction.")


def schema_text() -> str:
    """The scenario schema of docs/schema.md: every section's keys, and those of each shipped plant, law,
    controller and observer."""
    registry.load(*_PARTS)
    parts = [schema_markdown(ScenarioInfo, "[scenario]"), schema_markdown(LoopSettings, "[run]")]
    for name, cls in registry.plants.items():
        if not _shipped(cls):
            continue
        parts.append(schema_markdown(cls.Params, f"[plant] (model = \"{name}\")"))
    parts.append(schema_markdown(MjcfParams, "[plant] (any other model: a folder under models/ or an MJCF file)"))
    parts.append(schema_markdown(FrictionOptions, "[friction] (beside the law)"))
    for name, cls in registry.laws.items():
        if _shipped(cls):
            parts.append(schema_markdown(cls, f"[friction] or [friction.<joint>] law = \"{name}\""))
    for name, cls in REFERENCES.items():
        if _shipped(cls):
            parts.append(schema_markdown(cls, f"[reference] type = \"{name}\""))
    for name, (c, params) in registry.controllers.items():
        if params is not None and _shipped(c):
            parts.append(schema_markdown(params, f"[controller] type = \"{name}\""))
    for name, (c, params) in registry.observers.items():
        if params is not None and _shipped(c):
            parts.append(schema_markdown(params, f"[observer] type = \"{name}\""))
    parts.append(schema_markdown(SensorParams, "[sensors.<signal>]"))
    parts.append(schema_markdown(Outputs, "[outputs]"))
    parts.append(schema_markdown(AnalysisSettings, "[analysis]"))
    parts.append(schema_markdown(Study, "[study] (optional)"))
    return "\n".join(parts)


def _contract_markdown(c) -> str:
    import dataclasses

    lines = [f"**`{c.model}`**", "", "| kind | name | unit | MJCF element / meaning |", "|---|---|---|---|"]
    lines += [f"| joint | `{j.name}` | {j.unit} | {j.kind}{' (frictional)' if j.name in c.friction_joints else ''} |"
              for j in c.joints]
    lines += [f"| command | `{m.name}` | {m.unit} | actuator `{m.actuator}`: {m.doc} |" for m in c.commands]
    lines += [f"| signal | `{s.name}` | {s.unit} | {s.element}: {s.doc} |" for s in c.signals]
    lines += [f"| coordinate | `{k.name}` | {k.unit} | joint `{k.joint}`, reference `{'`, `'.join(k.keys)}`, "
              f"driven by `{k.command or '-'}` |" for k in c.coordinates]
    lines += [f"| constant | `{f.name}` | {f.metadata.get('unit', '')} | `{c.constants.__name__}`: "
              f"{f.metadata.get('doc', '')} |" for f in dataclasses.fields(c.constants)]
    return "\n".join(lines) + "\n"


def contracts_text() -> str:
    """The contract of every registered plant and of every other shipped model (on MjcfPlant), and what
    each controller and observer needs of one."""
    registry.load(*_PARTS)
    parts = [_contract_markdown(cls.declare(cls.Params())) for cls in registry.plants.values() if _shipped(cls)]
    for folder in sorted(p for p in models_dir().iterdir() if p.is_dir() and p.name not in registry.plants):
        parts.append(_contract_markdown(MjcfPlant.declare(MjcfParams(), str(model_xml(folder.name)))))
    rows = ["| section | type | constants | signals | commands | coordinates |", "|---|---|---|---|---|---|"]
    for section, parts_of in (("controller", registry.controllers), ("observer", registry.observers)):
        for name, (cls, _p) in parts_of.items():
            if cls is None or name == "none" or not _shipped(cls):
                continue
            coords = "every tracked one (each driven)" if getattr(cls, "needs_driven_coordinates", False) \
                else ", ".join(cls.needs_coordinates) or "-"
            rows.append(f"| {section} | `{name}` | {', '.join(cls.needs_constants) or '-'} | "
                        f"{', '.join(cls.needs_signals) or '-'} | {', '.join(cls.needs_commands) or '-'} | {coords} |")
    parts.append(
        "**What controllers and observers need** (checked when a scenario is loaded)\n\n" + "\n".join(rows) + "\n"
    )
    return "\n".join(parts)


def _window(name: str) -> str:
    """The window a metric summarises, from its name (the convention of analysis/metrics.py)."""
    if name.endswith("_tail") or "_tail_" in name or name in ("regime", "chatter", "tail_window_s"):
        return "the tail (`analysis.tail`)"
    if name.endswith("_window"):
        return "`analysis.rms_start` + `rms_length`"
    if name.endswith("_run") or name in ("rms_error", "control_energy", "max_abs_velocity", "saturation_fraction",
                                         "stick_intervals_over_1s", "longest_stick_s", "samples", "t_end_s",
                                         "simulated_s", "wall_time_s", "realtime_factor", "mujoco_warnings"):
        return "the whole run"
    if name.endswith("_final") or name == "final_error":
        return "the last sample"
    return "-"


def metrics_text() -> str:
    """Every metric a run can report (``registry.all_metrics()``: the generic ones and the paper packages'), as
    a Markdown table: name, unit, the window it summarises, who reports it and what it means (docs/metrics.md)."""
    per_coordinate = {n for f in families() if f.per_coordinate for n in f.names}
    owners = {}
    for plugin, index in registry.indexes().items():
        for name in (index or {}).get("metrics", {}).get("names", {}):
            owners[name] = f"`{plugin}` (its plant's runs)"
    rows = ["| metric | unit | window | reported by | meaning |", "|---|---|---|---|---|"]
    for name, (unit, meaning) in sorted(registry.all_metrics().items()):
        who = owners.get(name) or ("every run, per tracked coordinate" if name in per_coordinate
                                   else "every run" if name in METRICS else "a registered metric function")
        rows.append(f"| `{name}` | {unit} | {_window(name)} | {who} | {meaning.replace('|', chr(92) + '|')} |")
    return "\n".join(rows) + "\n"

