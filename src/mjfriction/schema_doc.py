"""The scenario schema as Markdown, generated from the parameter declarations.

The README's "Scenario schema" section is this text; a test keeps them equal.
"""

from __future__ import annotations

from .analysis.metrics import AnalysisSettings
from .controllers import CONTROLLERS
from .friction import LAWS
from .loop import LoopSettings
from .observers import OBSERVERS
from .params import schema_markdown
from .plants import PLANTS
from .references import REFERENCES
from .scenario import Outputs, ScenarioInfo, Study
from .sensors import SensorParams

__all__ = ["schema_text"]


def schema_text() -> str:
    parts = [schema_markdown(ScenarioInfo, "[scenario]"), schema_markdown(LoopSettings, "[run]")]
    for name, cls in PLANTS.items():
        parts.append(schema_markdown(cls.Params, f"[plant] (model = \"{name}\")"))
    for name, cls in LAWS.items():
        parts.append(schema_markdown(cls, f"[friction] law = \"{name}\""))
    for name, cls in REFERENCES.items():
        parts.append(schema_markdown(cls, f"[reference] type = \"{name}\""))
    for name, (_c, params) in CONTROLLERS.items():
        if params is not None:
            parts.append(schema_markdown(params, f"[controller] type = \"{name}\""))
    for name, (_c, params) in OBSERVERS.items():
        if params is not None:
            parts.append(schema_markdown(params, f"[observer] type = \"{name}\""))
    parts.append(schema_markdown(SensorParams, "[sensors.<signal>]"))
    parts.append(schema_markdown(Outputs, "[outputs]"))
    parts.append(schema_markdown(AnalysisSettings, "[analysis]"))
    parts.append(schema_markdown(Study, "[study] (optional)"))
    return "\n".join(parts)
