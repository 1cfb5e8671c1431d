"""Paper reports written from a sweep's rows: our tables beside the paper's numbers, and figures.

A sweep names its report with ``[sweep] report = "..."``; each function takes
``(rows, sweep, out_dir)`` and returns the files it wrote. The paper's numbers
are the CSVs in ``models/dcmotor/paper/`` (copies of P4's Tables 1-3).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ...analysis.plots import subplots
from ...paths import models_dir
from ...reporting.tables import write_table

__all__ = ["REPORTS", "p4_variant", "p4_table1", "p4_table2", "p4_fig5"]

P4_ORDER = ("PID", "Dither", "AEC I", "AEC II", "AEC III")


def p4_variant(row: dict) -> str:
    """Name of P4's controller a row ran (from observer.type and controller.dither)."""
    obs = row.get("observer.type", "none")
    if obs == "none":
        return "Dither" if row.get("controller.dither") else "PID"
    return {"aec1": "AEC I", "aec2": "AEC II", "aec3": "AEC III"}[obs]


def _paper(name: str) -> list[dict]:
    with open(models_dir() / "dcmotor" / "paper" / name, newline="") as f:
        return list(csv.DictReader(f))


def _num(text: str) -> float:
    return float(text) if text not in ("", None) else math.nan


def _fmt(v: float, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def _write(out: Path, stem: str, header: list[str], rows: list[list], title: str, notes: str) -> dict[str, Path]:
    md = write_table(out, stem, header, rows, title, notes, nan="")  # a missing value: an empty CSV cell
    return {stem + "_csv": out / f"{stem}.csv", stem + "_md": md}


def p4_table1(rows: list[dict], sweep, out: Path) -> dict[str, Path]:
    """Table 1 (50 Hz) and Table 3 (50 vs 100 Hz) beside P4's, and a Figs. 7-9-style bar plot."""
    ok = [r for r in rows if r["status"] == "ok"]
    sim: dict[tuple[str, float, float], float] = {}
    for r in ok:
        sim[(p4_variant(r), r["reference.frequency"], r.get("run.control_period", 0.02))] = r["rms_error_window"]
    paper = {
        (r["controller"].replace("AC III", "AEC III"), float(r["frequency_hz"])): r
        for r in _paper("leonard_table1.csv")
    }
    freqs = sorted({k[1] for k in sim}, reverse=True)
    files: dict[str, Path] = {}
    t1 = []
    for f in freqs:
        pid = sim.get(("PID", f, 0.02), math.nan)
        for name in P4_ORDER:
            ours = sim.get((name, f, 0.02), math.nan)
            pr = paper.get((name, f), {})
            red = (1 - ours / pid) * 100 if name != "PID" else math.nan
            t1.append([name, f, ours, red, _num(pr.get("rms_error_rad", "")), _num(pr.get("reduction_pct", ""))])
    files.update(_write(out, "table1", ["controller", "f (Hz)", "RMS error sim (rad)", "reduction sim (%)",
                                        "RMS error P4 (rad)", "reduction P4 (%)"], t1,
                        "P4 Table 1: RMS position error, 50 Hz (simulated beside the paper)",
                        "RMS over 16 s after the settle time of each controller (PID/dither 12 s here, "
                        "AEC I 400 s, AEC II/III 12 s); reduction relative to the PID benchmark at the same f."))
    if any(k[2] == 0.01 for k in sim):
        p3 = {float(r["frequency_hz"]): r for r in _paper("leonard_table3.csv")}
        t3 = []
        for f in freqs:
            line = [f]
            for name, col in (("AEC II", "aec2"), ("AEC III", "aec3")):
                for T, hz in ((0.02, "50hz"), (0.01, "100hz")):
                    pid = sim.get(("PID", f, T), math.nan)
                    line.append((1 - sim.get((name, f, T), math.nan) / pid) * 100)
                    line.append(_num(p3.get(f, {}).get(f"{col}_{hz}_pct", "")))
            t3.append(line)
        files.update(_write(out, "table3", ["f (Hz)", "AEC II 50 Hz sim", "AEC II 50 Hz P4", "AEC II 100 Hz sim",
                                            "AEC II 100 Hz P4", "AEC III 50 Hz sim", "AEC III 50 Hz P4",
                                            "AEC III 100 Hz sim", "AEC III 100 Hz P4"], t3,
                            "P4 Table 3: % RMS error reduction from PID, 50 vs 100 Hz (simulated beside the paper)",
                            "Each rate against the PID benchmark run at the same rate; the PID gains are those "
                            "optimised for 50 Hz at both rates (the sample rate is the only change)."))
    files.update(_score(sim, paper, freqs, out))
    fig, axes = subplots(1, 2, figsize=(11, 4.2), sharey=False)
    width = 0.16
    for ax, source in zip(axes, ("sim", "P4"), strict=True):
        for i, name in enumerate(P4_ORDER):
            vals = [
                sim.get((name, f, 0.02), math.nan)
                if source == "sim"
                else _num(paper.get((name, f), {}).get("rms_error_rad", ""))
                for f in freqs
            ]
            ax.bar(np.arange(len(freqs)) + (i - 2) * width, vals, width, label=name)
        ax.set_xticks(range(len(freqs)), [f"{f:g} Hz" for f in freqs])
        ax.set_ylabel("RMS position error (rad)")
        ax.set_title("simulated (this testbed)" if source == "sim" else "P4 (hardware)", fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("P4 Table 1: RMS position error by controller and frequency, 50 Hz", fontsize=11)
    fig.tight_layout()
    fig.savefig(out / "table1.png", dpi=120)
    files["table1_png"] = out / "table1.png"
    traces = _figs7_9(ok, out)
    if traces is not None:
        files["figs7_9_png"] = traces
    files.update(_estimates(ok, out))
    return files


PID_TOLERANCE = 0.30
"""A PID cell of Table 1 is reproduced within 30 % of P4's RMS error (issue 23's goal)."""
POINTS_TOLERANCE = 15.0
"""An improvement over PID that P4 prints is reproduced within 15 percentage points (issue 23's goal)."""


def _score(sim: dict, paper: dict, freqs: list[float], out: Path) -> dict[str, Path]:
    """Every cell P4 prints in Tables 1 and 3 against ours: PID errors within :data:`PID_TOLERANCE`,
    improvements within :data:`POINTS_TOLERANCE` points; cells P4 leaves empty are not scored."""
    p3 = {float(r["frequency_hz"]): r for r in _paper("leonard_table3.csv")}
    rows = []
    for f in freqs:
        pid = sim.get(("PID", f, 0.02), math.nan)
        p4_pid = _num(paper.get(("PID", f), {}).get("rms_error_rad", ""))
        d = 100 * (pid / p4_pid - 1)
        rows.append(["Table 1", "PID", f, 50, pid, p4_pid, f"{d:+.0f} %", "within 30 %",
                     "yes" if abs(d) <= 100 * PID_TOLERANCE else "no"])
        for name in P4_ORDER[1:]:
            for T, hz, printed in ((0.02, 50, _num(paper.get((name, f), {}).get("reduction_pct", ""))),
                                   (0.01, 100, _num(p3.get(f, {}).get(
                                       f"{'aec2' if name == 'AEC II' else 'aec3'}_100hz_pct", ""))
                                    if name in ("AEC II", "AEC III") else math.nan)):
                if math.isnan(printed) or (name, f, T) not in sim:
                    continue
                ours = 100 * (1 - sim[(name, f, T)] / sim.get(("PID", f, T), math.nan))
                rows.append(["Table 1" if T == 0.02 else "Table 3", name, f, hz, ours, printed,
                             f"{ours - printed:+.0f} points", "within 15 points",
                             "yes" if abs(ours - printed) <= POINTS_TOLERANCE else "no"])
    hit = sum(r[-1] == "yes" for r in rows)
    return _write(out, "score", ["table", "controller", "f (Hz)", "rate (Hz)", "sim", "P4", "difference", "target",
                                 "within"], rows,
                  "P4 Tables 1 and 3: every printed cell against the simulation",
                  f"{hit} of {len(rows)} cells within their target. PID: RMS error (rad); the others: % reduction "
                  "from PID at the same frequency and rate. Cells P4 leaves empty (dither at 1 Hz, AEC I at 0.1 Hz) "
                  "are reported in table1.md, not scored.")


P4_FK = 0.0813        # N·m, P4 section 4: kinetic friction 0.72 lbf·in (constant-velocity tests)
P4_FK_HAT = 0.09378   # N·m, P4 section 5: AEC II's converged estimate 0.83 lbf·in (1 lbf·in = 0.112985 N·m)


def _estimates(ok: list[dict], out: Path) -> dict[str, Path]:
    """AEC I/II kinetic estimates (window mean) beside the least-squares Coulomb fit of the true
    friction on the same run, the true Fc and P4's converged 0.83 lbf·in; table and plot."""
    rows = [r for r in ok if p4_variant(r) in ("AEC I", "AEC II") and r.get("fk_hat_mean_window") is not None]
    if not rows:
        return {}
    rows.sort(key=lambda r: (p4_variant(r), -r["reference.frequency"], -r.get("run.control_period", 0.02)))
    table = []
    for r in rows:
        fk = r["fk_hat_mean_window"]
        fit = math.nan if r.get("fk_fit_window") is None else r["fk_fit_window"]
        table.append([p4_variant(r), r["reference.frequency"], round(1 / r.get("run.control_period", 0.02)), fk, fit,
                      (fk / fit - 1) * 100, (fk / P4_FK - 1) * 100])
    files = _write(out, "estimates", ["controller", "f (Hz)", "rate (Hz)", "estimate (N·m)", "Coulomb fit (N·m)",
                                      "estimate vs fit (%)", "estimate vs Fc (%)"], table,
                   "P4 section 5: converged kinetic-friction estimates (simulated)",
                   f"Mean over the RMS window. Coulomb fit: least squares of the true friction to c·sgn(v) over "
                   f"the same window (the best a Coulomb regressor can reach). True Fc = {P4_FK} N·m; P4's AEC II "
                   f"converged to {P4_FK_HAT:.4g} N·m (0.83 lbf·in, +15 %).")
    fig, ax = subplots(figsize=(7.5, 4.2))
    ax.axhspan(0.8 * P4_FK, 1.2 * P4_FK, color="0.9", label="Fc ± 20 %")
    ax.axhline(P4_FK, color="k", lw=1, label="true Fc (0.72 lbf·in)")
    ax.axhline(P4_FK_HAT, color="k", lw=1, ls=":", label="P4's AEC II estimate (0.83 lbf·in)")
    for i, (name, hz) in enumerate([(n, h) for n in ("AEC II", "AEC I") for h in (50, 100)]):
        sel = [t for t in table if t[0] == name and t[2] == hz]
        if not sel:
            continue
        x = np.arange(len(sel)) + (i - 1.5) * 0.12
        ax.plot(x, [t[3] for t in sel], "o", color=f"C{i}", label=f"{name} {hz} Hz: estimate")
        ax.plot(x, [t[4] for t in sel], "_", color=f"C{i}", ms=14, mew=2, label=f"{name} {hz} Hz: Coulomb fit")
        ax.set_xticks(range(len(sel)), [f"{t[1]:g} Hz" for t in sel])
    ax.set_ylabel("kinetic friction (N·m)")
    ax.set_xlabel("reference frequency")
    ax.set_ylim(0, 0.11)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="lower left")
    ax.set_title("P4 section 5: converged kinetic-friction estimates of AEC II (model a) and AEC I "
                 "against the true friction", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "estimates.png", dpi=120)
    files["estimates_png"] = out / "estimates.png"
    return files


def _figs7_9(ok: list[dict], out: Path, f: float = 0.5) -> Path | None:
    """Figs. 7-9: |position error| of PID (solid) and AEC I, II, III (dashed) over the first 2 s of the window.

    Drawn from the logged runs at ``f`` Hz and 50 Hz (the sweep's ``log_runs``);
    P4 does not say which frequency its figures show, 0.5 Hz is assumed.
    """
    from ...sinks.mcap_sink import read_mcap

    logged = {p4_variant(r): r for r in ok if r.get("log_dir") and r["reference.frequency"] == f
              and r.get("run.control_period", 0.02) == 0.02}
    if "PID" not in logged or not any(n in logged for n in ("AEC I", "AEC II", "AEC III")):
        return None

    def trace(r):
        d = read_mcap(Path(r["log_dir"]) / "run.mcap")
        t = np.asarray(d.signals["/state/true"]["t"])
        e = np.abs(
            np.asarray(d.signals["/reference"]["x_d"]) - np.asarray(d.signals["/state/true"]["x"])
        )  # as rms_error_window
        t0 = r.get("analysis.rms_start", 12.0)
        keep = (t >= t0 - 1e-9) & (t < t0 + 2.0 - 1e-9)
        return t[keep] - t0, e[keep]

    tp, ep = trace(logged["PID"])
    names = [n for n in ("AEC I", "AEC II", "AEC III") if n in logged]
    fig, axes = subplots(len(names), 1, figsize=(8, 2.6 * len(names)), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=True):
        fig_no = {"AEC I": 7, "AEC II": 8, "AEC III": 9}[name]
        ta, ea = trace(logged[name])
        ax.plot(tp, ep, "-", color="k", lw=1.2, label="PID benchmark")
        ax.plot(ta, ea, "--", color="C3", lw=1.2, label=name)
        ax.set_title(f"Fig. {fig_no}: position error for {name} compared to the benchmark PID controller "
                     f"(f = {f:g} Hz, 50 Hz)", fontsize=9)
        ax.set_ylabel("|error| (rad)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time from the start of the RMS window (s)")
    fig.tight_layout()
    path = out / "figs7_9.png"
    fig.savefig(path, dpi=120)
    return path


def p4_table2(rows: list[dict], sweep, out: Path) -> dict[str, Path]:
    """Table 2: 15 initial positions at 0.5 Hz (PID RMS, AEC II/III reductions), mean and std."""
    ok = [r for r in rows if r["status"] == "ok"]
    by: dict[tuple[float, str], float] = {
        (r["plant.initial_position"], p4_variant(r)): r["rms_error_window"] for r in ok
    }
    paper = {float(r["initial_position_rad"]): r for r in _paper("leonard_table2.csv")}
    table, cols = [], {"pid": [], "a2": [], "a3": []}
    for x0 in sorted({k[0] for k in by}):
        pid = by.get((x0, "PID"), math.nan)
        a2 = (1 - by.get((x0, "AEC II"), math.nan) / pid) * 100
        a3 = (1 - by.get((x0, "AEC III"), math.nan) / pid) * 100
        pr = paper.get(x0, {})
        table.append([x0, pid, a2, a3, _num(pr.get("pid_rms_error_rad", "")), _num(pr.get("aec2_reduction_pct", "")),
                      _num(pr.get("aec3_reduction_pct", ""))])
        for k, v in (("pid", pid), ("a2", a2), ("a3", a3)):
            cols[k].append(v)
    mean = [float(np.nanmean(cols[k])) for k in ("pid", "a2", "a3")]
    std = [float(np.nanstd(cols[k], ddof=1)) for k in ("pid", "a2", "a3")]
    table.append(["mean", *mean, 0.0074, 27.0, 38.0])
    table.append(["std", *std, 0.00087, 6.4, 8.9])
    return _write(out, "table2", ["initial position (rad)", "PID RMS sim (rad)", "AEC II red. sim (%)",
                                  "AEC III red. sim (%)", "PID RMS P4 (rad)", "AEC II red. P4 (%)",
                                  "AEC III red. P4 (%)"], table,
                  "P4 Table 2: initial positions at f = 0.5 Hz (simulated beside the paper)",
                  "The torque ripple makes the result depend on where the motion is centred.")


def p4_fig5(rows: list[dict], sweep, out: Path) -> dict[str, Path]:
    """Fig. 5a (RMS error against a fixed omega, per frequency) and Fig. 5b (omega_opt against RMS velocity, fitted
    line)."""
    f0 = sweep.base.reference.by_coordinate[
        0
    ].frequency  # a single-frequency sweep (Fig. 5a alone) sets it in [set], not as an axis
    ok = [{"reference.frequency": f0, **r} for r in rows if r["status"] == "ok"]
    freqs = sorted({r["reference.frequency"] for r in ok})
    fig, (a, b) = subplots(1, 2, figsize=(11, 4.2))
    pts = []
    for f in freqs:
        rs = sorted((r for r in ok if r["reference.frequency"] == f), key=lambda r: r["observer.omega"])
        om = np.array([r["observer.omega"] for r in rs])
        err = np.array([r["rms_error_window"] for r in rs])
        k = int(np.argmin(err))
        if 0 < k < len(om) - 1:  # parabola through the minimum and its neighbours (in log omega)
            x = np.log(om[k - 1:k + 2])
            c = np.polyfit(x, err[k - 1:k + 2], 2)
            w_opt = float(np.exp(-c[1] / (2 * c[0]))) if c[0] > 0 else float(om[k])
        else:
            w_opt = float(om[k])
        v_rms = float(np.mean([r["rms_velocity_window"] for r in rs]))
        pts.append((f, v_rms, w_opt, float(err[k])))
        a.plot(om, err, ".-", label=f"f = {f:g} Hz (thd_rms {v_rms:.2f} rad/s)")
        a.plot([w_opt], [np.interp(w_opt, om, err)], "kx")
    a.set_xscale("log")
    a.set_xlabel("omega = 1/tau (1/s)")
    a.set_ylabel("RMS position error (rad)")
    a.set_title("Fig. 5a: RMS error against a fixed omega (x: omega_opt)", fontsize=10)
    a.legend(fontsize=7)
    a.grid(True, alpha=0.3)
    v = np.array([p[1] for p in pts])
    w = np.array([p[2] for p in pts])
    b.plot(v, w, "o", label="omega_opt (this testbed)")
    if len(w) >= 2:  # Fig. 5b needs several frequencies; a single Fig. 5a series has no line
        slope, intercept = (float(c) for c in np.polyfit(v, w, 1))
        pred = slope * v + intercept
        r2 = float(1 - np.sum((w - pred) ** 2) / np.sum((w - w.mean()) ** 2)) if len(w) > 2 else 1.0
        vv = np.linspace(0, v.max() * 1.1, 50)
        b.plot(vv, slope * vv + intercept, "-", label=f"fit: {slope:.2f}*thd_rms + {intercept:.2f}  (R² = {r2:.3f})")
    else:
        slope = intercept = r2 = math.nan
    b.plot([0.3], [3.5], "s", mfc="none", label="P4: 3.5 1/s at 0.3 rad/s")
    b.set_xlabel("RMS velocity (rad/s)")
    b.set_ylabel("omega_opt (1/s)")
    b.set_title("Fig. 5b: omega_opt against RMS velocity", fontsize=10)
    b.legend(fontsize=8)
    b.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig5.png", dpi=120)
    files = _write(out, "fig5", ["f (Hz)", "RMS velocity (rad/s)", "omega_opt (1/s)", "RMS error at omega_opt (rad)"],
                   [list(p) for p in pts], "P4 Fig. 5b: optimal omega against RMS velocity",
                   (f"Fitted line: omega_opt = {slope:.4g} * thd_rms + {intercept:.4g} (R² = {r2:.4f}); "
                    if len(w) >= 2 else "One frequency: no Fig. 5b line. ")
                   + "P4: 3.5 1/s at 0.3 rad/s (f = 0.25 Hz).")
    files["fig5_png"] = out / "fig5.png"
    (out / "fig5_fit.txt").write_text(f"slope {slope!r}\nintercept {intercept!r}\nr2 {r2!r}\n")
    files["fig5_fit"] = out / "fig5_fit.txt"
    return files


REPORTS = {"p4_table1": p4_table1, "p4_table2": p4_table2, "p4_fig5": p4_fig5}
"""The sweep reports of P4, registered by :mod:`mjfriction.papers.p4`."""
