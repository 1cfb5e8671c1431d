"""Plots of runs (PNG), titled with the paper figure they stand for."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plot_run", "plot_study"]


def plot_run(data, path: str | Path, title: str = "") -> Path:
    """Position, velocity, friction (true and estimated) and command against time."""
    st = data["/state/true"]
    t = st["t"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    ref = data.signals.get("/reference")
    if ref is not None and any(ref["x_d"] != 0):
        ax[0].plot(ref["t"], ref["x_d"], "k--", lw=1, label="input (desired) position")
    ax[0].plot(t, st["x"], lw=1.2, label="output position x")
    ax[0].set_ylabel("position (m)")
    if ref is not None and any(ref["v_d"] != 0):
        ax[1].plot(ref["t"], ref["v_d"], "k--", lw=1, label="input velocity")
    elif "v1" in st:
        ax[1].plot(t, st["v1"], "k--", lw=1, label="driver velocity v1")
    ax[1].plot(t, st["v"], lw=1.0, label="output velocity v")
    ax[1].set_ylabel("velocity (m/s)")
    fr = data.signals.get("/friction/true", {})
    for n in fr:
        if n != "t":
            ax[2].plot(fr["t"], fr[n], lw=1.0, label=f"true friction ({n})")
    est = data.signals.get("/friction/estimate")
    if est is not None:
        ax[2].plot(est["t"], est["F_hat"], lw=1.0, label="estimated friction F_hat")
    ax[2].set_ylabel("friction (N)")
    cmd = data.signals.get("/command", {})
    for n in cmd:
        if n != "t":
            ax[3].plot(cmd["t"], cmd[n], lw=1.0, label=f"command {n}")
    if "spring" in st:
        ax[3].plot(t, st["spring"], lw=1.0, label="string force")
    ax[3].set_ylabel("force (N)")
    ax[3].set_xlabel("time (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
        if a.lines:
            a.legend(loc="best", fontsize=8)
    fig.suptitle(title or "mjfriction run")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_study(datas, labels, path: str | Path, title: str = "") -> Path:
    """Positions of several runs against the common reference (e.g. P1 Fig. 7 right)."""
    fig, ax = plt.subplots(1, 1, figsize=(9, 5))
    ref = datas[0].signals.get("/reference")
    if ref is not None:
        ax.plot(ref["t"], ref["x_d"], "k--", lw=1, label="input position")
    for d, lab in zip(datas, labels):
        ax.plot(d["/state/true"]["t"], d["/state/true"]["x"], lw=1.1, label=lab)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
