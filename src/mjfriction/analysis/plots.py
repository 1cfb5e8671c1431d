"""Plots of runs (PNG), titled with the paper figure they stand for, in the plant's own units."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["envelope", "plot_run", "plot_study", "save_figure", "subplots"]

ENVELOPE_BINS = 4096
"""Bins of a long line's min/max envelope (:func:`envelope`): four per pixel column of a 9 in figure at 110 dpi
(with two, 0.1 % of a noisy line's pixels differed by more than half their range from the whole line's)."""


def envelope(t, y, bins: int = ENVELOPE_BINS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` as the plot draws it: a record longer than ``4 * bins`` samples as its min/max envelope, the
    smallest and the largest sample of each of ``bins`` consecutive chunks in time order (the first and last
    samples kept), which draws as the whole line does at the figure's resolution (a line through 100 000
    samples covers each pixel column from its least to its largest value); a shorter record as it is. The
    whole 1000 s record of ``p1_observer`` took 0.6 s to plot, most of it Matplotlib placing the legends
    clear of 100 000 points. NaN (a gap) is kept where a whole chunk is NaN."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    n = len(y)
    if n <= 4 * bins:
        return t, y
    per = -(-n // bins)
    pad = per * bins - n
    chunks = np.concatenate([y, np.full(pad, y[-1])]).reshape(bins, per)
    finite = np.isfinite(chunks)
    lo = np.argmin(np.where(finite, chunks, np.inf), axis=1)
    hi = np.argmax(np.where(finite, chunks, -np.inf), axis=1)
    base = np.arange(bins) * per
    idx = np.unique(np.concatenate([[0, n - 1], np.minimum(base + lo, n - 1), np.minimum(base + hi, n - 1)]))
    return t[idx], y[idx]


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, **kw):
    """``(Figure, axes)`` like ``pyplot.subplots``, without pyplot: the figure belongs to no backend and no
    global state (a notebook's backend is left as it is; nothing needs closing). ``kw`` go to
    ``Figure.subplots`` (``sharex``, ``squeeze``, ...)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)


def save_figure(fig, path, title: str | None = None, fontsize: int = 10) -> Path:
    """Title ``fig`` (the figure it stands for), lay it out and write it to ``path`` (PNG, 110 dpi)."""
    if title:
        fig.suptitle(title, fontsize=fontsize)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110, metadata={"Title": title} if title else None)  # the report's caption
    return path


def _by_unit(names: list[str], units: dict[str, str]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for n in names:
        out.setdefault(units.get(n, ""), []).append(n)
    return out


def plot_run(data, path: str | Path | None = None, title: str = "", contract=None):
    """Position and velocity of every tracked coordinate (with the reference), friction and commands.

    ``contract`` (the plant's :class:`~mjfriction.plants.contract.Contract`; a recorded run's:
    :func:`mjfriction.run.runner.run_contract`) gives the coordinates, their signals and units (without one,
    the friction and the commands alone); every axis is labelled with the unit the log carries. Returns the
    ``matplotlib.figure.Figure`` (``path=None``) or the PNG written.
    """
    st = data["/state/true"]
    su = data.units.get("/state/true", {})
    t = st["t"]
    ref = data.signals.get("/reference")
    coords = contract.coordinates if contract is not None else ()
    fr = data.signals.get("/friction/true", {})
    fr_units = _by_unit([n for n in fr if n != "t"], data.units.get("/friction/true", {}))
    cmd = data.signals.get("/command", {})
    cmd_units = _by_unit([n for n in cmd if n != "t"], data.units.get("/command", {}))
    rows = 2 * len(coords) + len(fr_units) + len(cmd_units)
    fig, ax = subplots(max(rows, 1), 1, figsize=(9, 2.5 * max(rows, 1) + 0.5), sharex=True, squeeze=False)
    ax = ax[:, 0]
    k = 0
    for c in coords:
        kq, kv, _ = c.keys
        if ref is not None and kq in ref and np.any(ref[kq] != 0):
            ax[k].plot(*envelope(ref["t"], ref[kq]), "k--", lw=1, label=f"desired {c.name}")
        label = c.position if c.position == c.name else f"{c.name} ({c.position})"
        ax[k].plot(*envelope(t, st[c.position]), lw=1.2, label=label)
        ax[k].set_ylabel(f"{c.name} ({su.get(c.position, c.unit)})")
        k += 1
        if ref is not None and kv in ref and np.any(ref[kv] != 0):
            ax[k].plot(*envelope(ref["t"], ref[kv]), "k--", lw=1, label=f"desired {c.velocity}")
        ax[k].plot(*envelope(t, st[c.velocity]), lw=1.0, label=f"{c.velocity}")
        ax[k].set_ylabel(f"{c.velocity} ({su.get(c.velocity, c.unit + '/s')})")
        k += 1
    est = data.signals.get("/friction/estimate")
    est_units = data.units.get("/friction/estimate", {})
    for unit, names in fr_units.items():
        for n in names:  # the true friction wide and pale under the estimate, so both stay readable
            ax[k].plot(*envelope(fr["t"], fr[n]), lw=3.0, alpha=0.45, color="C0", label=f"true friction ({n})")
        if est is not None and "F_hat" in est and est_units.get("F_hat") == unit:
            ax[k].plot(*envelope(est["t"], est["F_hat"]), lw=1.0, ls="--", color="C3",
                       label="estimated friction F_hat")
        ax[k].set_ylabel(f"friction ({unit})")
        k += 1
    for unit, names in cmd_units.items():
        for n in names:
            ax[k].plot(*envelope(cmd["t"], cmd[n]), lw=1.0, label=f"command {n}")
        ax[k].set_ylabel(f"command ({unit})")
        k += 1
    ax[-1].set_xlabel("time (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
        if a.lines:
            a.legend(loc="best", fontsize=8)
    fig.suptitle(title or "mjfriction run")
    fig.tight_layout()
    if path is None:
        return fig
    path = Path(path)
    fig.savefig(path, dpi=110, metadata={"Title": title or "mjfriction run"})
    return path


def plot_study(datas, labels, path: str | Path, title: str = "", contract=None) -> Path:
    """Tracked positions of several runs against the common reference (e.g. P1 Fig. 7 right)."""
    coords = contract.coordinates if contract is not None else ()
    fig, axes = subplots(max(len(coords), 1), 1, figsize=(9, 4 * max(len(coords), 1) + 1), squeeze=False)
    ref = datas[0].signals.get("/reference")
    units = datas[0].units.get("/state/true", {})
    for ax, c in zip(axes[: len(coords), 0], coords, strict=True):  # no coordinate: one empty panel
        if ref is not None and c.keys[0] in ref:
            ax.plot(*envelope(ref["t"], ref[c.keys[0]]), "k--", lw=1, label=f"desired {c.name}")
        for d, lab in zip(datas, labels, strict=True):
            ax.plot(*envelope(d["/state/true"]["t"], d["/state/true"][c.position]), lw=1.1, label=lab)
        ax.set_ylabel(f"{c.name} ({units.get(c.position, c.unit)})")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path
