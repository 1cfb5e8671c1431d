"""A fit's report: MAE per trajectory type (``report.md``, ``report.csv``) and measured against simulated
angles for one log of each trajectory type (``report.png``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..reporting.tables import write_table
from .bench import log_mae
from .evaluate import Evaluator, summarize
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["write_fit_report"]


def write_fit_report(out: str | Path, logs: list[MeasuredLog], model: BenchModel, workers: int = 1,
                     executor: str = "local", address: str | None = None) -> dict:
    """Evaluate ``model`` on ``logs`` (its training logs) and write the report; returns the summary."""
    from ..analysis.plots import save_figure, subplots

    out = Path(out)
    with Evaluator(logs, workers=workers, physics_dt=model.training.get("physics_dt"), executor=executor,
                   address=address) as ev:
        sims = ev.simulate(model)
    maes = np.array([log_mae(lg, q) for lg, q in zip(logs, sims, strict=True)])
    s = summarize(logs, maes, model)
    rows = [[k, s["logs_by_trajectory"][k], f"{v:.4f}"] for k, v in s["mae_by_trajectory"].items()]
    rows.append(["all", len(logs), f"{s['mae']:.4f}"])
    write_table(out, "report", ["trajectory", "logs", "MAE (rad)"], rows,
                title=f"{model.model}: MAE by trajectory type on its training logs",
                notes=f"{model.source}. MAE: the mean over logs of each log's mean |q_sim - q_log| (BAM's convention).")
    shown = {}
    for lg, q in zip(logs, sims, strict=True):
        shown.setdefault(lg.trajectory or "(none)", (lg, q))
    fig, axes = subplots(len(shown), 1, figsize=(9, 2.3 * len(shown) + 0.5), squeeze=False)
    for ax, (traj, (lg, q)) in zip(axes[:, 0], sorted(shown.items()), strict=True):
        ax.plot(lg.t - lg.t[0], lg.goal, color="0.6", lw=0.8, label="goal")
        ax.plot(lg.t - lg.t[0], lg.position, color="k", lw=1.0, label="measured")
        ax.plot(lg.t - lg.t[0], q, color="C3", lw=1.0, ls="--", label=f"simulated ({model.model})")
        ax.set_ylabel("q (rad)")
        ax.set_title(f"{traj}: {lg.name} (m = {lg.mass:g} kg, l = {lg.length:g} m, kp = {lg.kp:g}); "
                     f"MAE {log_mae(lg, q):.4f} rad", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("t (s)")
    save_figure(fig, out / "report.png")
    return s
