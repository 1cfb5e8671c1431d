"""Plots of a sweep: a metric against one axis, and a 2-D map over two axes."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import numpy as np  # noqa: E402

from .metrics import METRICS, REGIMES, metric_base  # noqa: E402
from .plots import subplots

__all__ = ["plot_line", "plot_map"]

_REGIME_MARK = {"steady sliding": ("o", "steady sliding"), "stuck": ("x", "stuck through the window"),
                "oscillating": ("^", "oscillating, no stick"), "at rest": ("s", "at rest")}


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _label(metric: str, units: dict | None = None) -> str:
    table = units or METRICS
    unit = table.get(metric, table.get(metric_base(metric), ("", "")))[0]
    return f"{metric} [{unit}]" if unit and unit != "-" else metric


def _sort_key(v):
    return (0, v, "") if _num(v) else (1, 0, str(v))


def _axis_label(key: str, units: dict | None) -> str:
    u = (units or {}).get(key, "")
    return f"{key} [{u}]" if u and u not in ("-", "") else key


def plot_line(rows: list[dict], x: str, metric: str, path: Path, title: str, *, group: str = "",
              log_x: bool = False, units: dict | None = None, metric_units: dict | None = None) -> Path:
    """``metric`` against axis ``x``: each run as a dot, mean and ±1 std (over seeds and any other axes) as a band.

    With ``group``, one curve per value of that axis.
    """
    ok = [r for r in rows if r["status"] == "ok" and _num(r.get(metric))]
    fig, ax = subplots(figsize=(7, 4.2))
    groups = sorted({r.get(group) for r in ok}, key=_sort_key) if group else [None]
    for gv in groups:
        rs = [r for r in ok if not group or r.get(group) == gv]
        xs = sorted({r[x] for r in rs})
        ys = [np.array([r[metric] for r in rs if r[x] == xv], dtype=float) for xv in xs]
        mean = np.array([y.mean() for y in ys])
        std = np.array([y.std(ddof=1) if len(y) > 1 else 0.0 for y in ys])
        gu = (units or {}).get(group, "")
        lab = (f"{group} = {gv:.3g} {gu}" if _num(gv) else f"{group} = {gv}") if group else "mean ± 1 std"
        line, = ax.plot(xs, mean, "-", lw=1.6, label=lab)
        ax.fill_between(xs, mean - std, mean + std, color=line.get_color(), alpha=0.2, lw=0)
        ax.plot([r[x] for r in rs], [r[metric] for r in rs], ".", color=line.get_color(), ms=4, alpha=0.6)
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        ax.plot([], [], " ", label=f"{len(failed)} failed run(s) not shown")
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(_axis_label(x, units))
    ax.set_ylabel(_label(metric, metric_units))
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def _edges(vals: np.ndarray, log: bool) -> np.ndarray:
    v = np.log(vals) if log else vals.astype(float)
    if len(v) == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        mid = (v[1:] + v[:-1]) / 2
        e = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.exp(e) if log else e


def plot_map(rows: list[dict], x: str, y: str, metric: str, path: Path, title: str, *, log_x: bool = False,
             log_y: bool = False, regime: bool = True, units: dict | None = None,
             metric_units: dict | None = None) -> Path:
    """``metric`` (mean over seeds and other axes) over the grid of axes ``x`` and ``y``.

    Cells with no successful run are grey. With ``regime`` and a ``regime``
    column, cells whose regime is not stick-slip get a marker (legend).
    """
    xs = np.array(sorted({r[x] for r in rows}), dtype=float)
    ys = np.array(sorted({r[y] for r in rows}), dtype=float)
    categorical = metric == "regime"
    Z = np.full((len(ys), len(xs)), np.nan)
    marks: dict[str, list[tuple[float, float]]] = {}
    for j, yv in enumerate(ys):
        for i, xv in enumerate(xs):
            cell = [r for r in rows if r[x] == xv and r[y] == yv and r["status"] == "ok"]
            if not cell:
                continue
            if categorical:
                regs = [r.get("regime") for r in cell]
                Z[j, i] = REGIMES.index(max(set(regs), key=regs.count)) if regs[0] in REGIMES else np.nan
            else:
                vals = [r[metric] for r in cell if _num(r.get(metric))]
                Z[j, i] = np.mean(vals) if vals else np.nan
                regs = [r.get("regime") for r in cell if r.get("regime")]
                if regime and regs:
                    top = max(set(regs), key=regs.count)
                    if top in _REGIME_MARK:
                        marks.setdefault(top, []).append((xv, yv))
    fig, ax = subplots(figsize=(7, 5))
    ax.set_facecolor("0.85")
    if categorical:
        cmap = matplotlib.colors.ListedColormap(matplotlib.colormaps["tab10"].colors[: len(REGIMES)])
        mesh = ax.pcolormesh(_edges(xs, log_x), _edges(ys, log_y), Z, cmap=cmap, vmin=-0.5, vmax=len(REGIMES) - 0.5)
        cb = fig.colorbar(mesh, ax=ax, ticks=range(len(REGIMES)))
        cb.ax.set_yticklabels(REGIMES)
    else:
        mesh = ax.pcolormesh(_edges(xs, log_x), _edges(ys, log_y), np.ma.masked_invalid(Z), cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=_label(metric, metric_units))
        for reg, pts in marks.items():
            m, lab = _REGIME_MARK[reg]
            ax.plot(*zip(*pts, strict=True), m, mfc="none", mec="white", ms=8, mew=1.5, ls="none", label=lab)
        if marks:
            ax.legend(fontsize=8, loc="upper left", framealpha=0.7)
    if log_x:
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel(_axis_label(x, units))
    ax.set_ylabel(_axis_label(y, units))
    ax.set_title(title + ("\n(grey: no successful run)" if np.isnan(Z).any() else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
