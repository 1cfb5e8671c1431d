"""Several models scored on the same logs: one row per model, the MAE overall and per trajectory type."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..reporting.tables import write_table
from .evaluate import Evaluator
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["compare"]


def compare(logs: list[MeasuredLog], models: list[BenchModel], names: list[str], out: str | Path,
            workers: int = 1, executor: str = "local", address: str | None = None) -> Path:
    """``compare.csv`` and ``compare.md`` in ``out`` (MAE in rad, BAM's convention); returns the Markdown."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    types = sorted({lg.trajectory or "(none)" for lg in logs})
    rows = []
    with Evaluator(logs, workers=workers, executor=executor, address=address) as ev:
        for model, name in zip(models, names, strict=True):
            e = ev.maes(model)
            by = [float(np.mean([x for lg, x in zip(logs, e, strict=True) if (lg.trajectory or "(none)") == t]))
                  for t in types]
            rows.append([Path(name).parent.name + "/" + Path(name).name, model.model, f"{np.mean(e):.4f}",
                         *[f"{x:.4f}" for x in by]])
    masses = ", ".join(f"{m:g}" for m in sorted({lg.mass for lg in logs}))
    return write_table(out, "compare", ["parameters", "model", "MAE all (rad)", *[f"{t} (rad)" for t in types]],
                       rows, title=f"MAE of each model on {len(logs)} logs (masses {masses} kg)",
                       notes="Each log's mean |q_sim - q_log| over all its samples, averaged over logs (BAM's "
                             "convention); the bench of docs/identification.md.")
