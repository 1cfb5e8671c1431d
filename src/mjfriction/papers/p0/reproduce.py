"""P0's reproductions in one call (``mjfriction p0-report [--quick] [--out DIR]``).

* ``design1.md/.csv``, ``fig4.png``: design 1's step response with exact, over- and under-compensation at
  g = 1 and at the retuned gains (:mod:`.retune`), beside P0's 0.66 and 1.3;
* ``describing_function.md/.csv``, ``nyquist.png``: the limit cycles the describing function predicts
  (:mod:`.df`) against the simulated ones;
* ``design2.md/.csv``, ``figs6_8.png``: design 2 with k = 150 (exact compensation) and the compensator at
  the maximum expected friction with k = 180, 250, 750 (true friction 30 % lower) and k = 1500 (2 x 30 %):
  the oscillation left at the set-point (position and velocity amplitudes) beside P0's a ~ 0.022 and 0.04.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...paths import scenarios_dir
from ...reporting.reproduction import Context, Part, Table, run_stages

__all__ = ["reproduce", "DESIGN2_CASES", "STAGES"]

QUICK_START = (0.75, 1.20)
"""Where the quick form's scans of g start (the full form's start at g = 1): about 0.1 beyond P0's answers,
0.66 and 1.3 (assumed: the full form finds no restoring g between 1 and these, so both give the same g)."""

SAME_GRID_POINT = {"abs": 0.005}
"""The quick form's g against the full form's: the same point of the 0.01 grid."""

OVER30 = ["observer.fc=8.0", "observer.fs=33.3"]
DESIGN2_CASES = (("k = 150, exact", ["controller.k=150.0"], None),
                 ("k = 180, 30 % over", ["controller.k=180.0", *OVER30], None),
                 ("k = 250, 30 % over", ["controller.k=250.0", *OVER30], None),
                 ("k = 750, 30 % over", ["controller.k=750.0", *OVER30], 0.022),
                 ("k = 1500, 2 x 30 % over", ["controller.k=1500.0", *OVER30, "friction.fc=4.0", "friction.fs=16.7"],
                  0.04))
"""(label, overrides of scenarios/p0_design2.toml, P0's limit-cycle amplitude a where it gives one)."""



def _period(res) -> float:
    """The run's ``cycle_period_tail`` (s), ``nan`` where the tail window cannot resolve it (summary null)."""
    p = res.summary.get("cycle_period_tail")
    return math.nan if p is None else float(p)

def _plot(runs, path, title):
    from ...analysis.plots import save_figure, subplots

    fig, ax = subplots(2, 1, figsize=(8, 5.4), sharex=True)
    ref = runs[0][1].data["/reference"]
    ax[0].plot(ref["t"], ref["x_d"], "k:", lw=0.8, label="reference")
    for label, res in runs:
        st = res.data["/state/true"]
        ax[0].plot(st["t"], st["x"], lw=1.0, label=label)
        ax[1].plot(st["t"], st["v"], lw=0.8, label=label)
    ax[0].set_ylabel("y (m)")
    ax[1].set_ylabel("y_dot (m/s)")
    ax[1].set_xlabel("time (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7, loc="lower right")
    return save_figure(fig, path, title)


def _tail_amplitudes(res) -> tuple[float, float]:
    st = res.data["/state/true"]
    w = st["t"] >= st["t"][-1] - res.scenario.analysis.tail
    return 0.5 * float(np.ptp(st["x"][w])), 0.5 * float(np.ptp(st["v"][w]))


def _design1(ctx: Context) -> Part:
    """Fig. 4: design 1 with exact, over- and under-compensation at g = 1 and at the retuned gains."""
    from .retune import response, search

    ctx.progress("P0: design 1, exact / over / under compensation; searching the retuned gains")
    # the 0.01 grid scanned from g = 1 (full) or from QUICK_START (quick) towards the answer (retune.search)
    top, bottom = (1.0, 1.0) if not ctx.quick else QUICK_START
    found = {}
    for case, grid in (("over", np.round(np.arange(0.30, top + 1e-9, 0.01), 2)),
                       ("under", np.round(np.arange(bottom, 2.0 + 1e-9, 0.01), 2))):
        g, scanned = search(case, grid)
        found[case] = g
        for r in scanned:  # keep the runs the table shows (g = 1 and the answer), not every scanned one
            if r["g"] in (1.0, g):
                found[(case, r["g"])] = r
        del scanned
    g_over, g_under = found["over"], found["under"]
    rows, plots = [], []
    for case, g, paper in (("exact", 1.0, None), ("over", 1.0, None), ("over", g_over, 0.66), ("under", 1.0, None),
                           ("under", g_under, 1.3)):
        r = found.get((case, g)) or response(case, g)
        rows.append([case, g, paper, r["amplitude"], r["final_error"], "yes" if r["restored"] else "no"])
        plots.append((f"{case}, g = {g:g}", r["result"]))
    del found
    ctx.results.update(g_over=g_over, g_under=g_under)
    scan = (f"scanned on the 0.01 grid from g = {top:g} downwards and from g = {bottom:g} upwards to the first "
            f"restoring g" + (" (quick form: it starts near P0's answers)" if ctx.quick else ""))
    table = Table("design1", "P0 Fig. 4: design 1, exact, over- and under-compensation",
                  f"True friction over: (4, 16.7) N, under: (8, 33.3) N, the compensator at (6, 25) N; "
                  f"a 2 m step. Restored: oscillation amplitude < 1 mm and |final error| < 1 % of the step "
                  f"(papers/p0/retune.py); the retuned g {scan}.",
                  ["case", "g", "P0's g", "oscillation amplitude (m)", "final error (m)", "restored"], rows)
    return Part(files={"design1": table, "fig4": _plot(plots, ctx.out / "fig4.png", "P0 Fig. 4: first design, "
                                                       "desired/exact (g = 1), over- and under-compensation, and "
                                                       "the retuned gains")},
                checks=[("retuned g removing the oscillation (P0: 0.66)", g_over, "within 10 % of 0.66",
                         abs(g_over / 0.66 - 1) < 0.10, SAME_GRID_POINT),
                        ("retuned g removing the steady-state error (P0: 1.3)", g_under, "within 10 % of 1.3",
                         abs(g_under / 1.3 - 1) < 0.10, SAME_GRID_POINT)],
                summary={"g_over": g_over, "g_under": g_under, "paper": {"g_over": 0.66, "g_under": 1.3}})


def _design2(ctx: Context) -> Part:
    """Figs. 6-8: design 2, the oscillation at the set-point against k."""
    from ...run.runner import run_scenario

    ctx.progress("P0: design 2 with k = 150, 180, 250, 750, 1500")
    rows2, runs2 = [], []
    for label, ov, paper_a in DESIGN2_CASES:
        res = run_scenario(scenarios_dir() / "p0_design2.toml", ov, write=False)
        ax, av = _tail_amplitudes(res)
        rows2.append([label, ax, av, res.summary["final_error"], _period(res), paper_a])
        runs2.append((label, res))
    ctx.results["design2_runs"] = runs2
    table = Table("design2", "P0 Figs. 6-8: design 2, oscillation at the set-point against k",
                  "Over the last 3 s of a 10 s run after a 2 m step. P0's 'a' is the limit cycle's amplitude; the "
                  "text does not say of which signal (the describing function's input is the applied force, its "
                  "output the velocity).",
                  ["case", "position amplitude (m)", "velocity amplitude (m/s)", "final error (m)",
                   "dominant period (s; - where the 3 s window cannot resolve it)", "P0's a"], rows2)
    return Part(files={"design2": table, "figs6_8": _plot(runs2, ctx.out / "figs6_8.png", "P0 Figs. 6-8: second "
                                                         "design, k = 150 (exact) and k = 180 ... 1500 with "
                                                         "over-compensation")},
                summary={"design2": [dict(zip(["case", "x_amp", "v_amp", "final_error", "period", "paper_a"], r,
                                              strict=True)) for r in rows2]})


def _describing_function(ctx: Context) -> Part:
    """Section 3: the describing function's (and the exact relay loop's) limit cycles against the simulated."""
    from ...run.runner import run_scenario
    from .df import plot_nyquist, predict_design1, predict_design1_exact, predict_design2
    from .retune import CASES

    ctx.progress("P0: describing-function predictions against the simulated limit cycles")
    rows3 = []
    for g in (1.0, 0.9, 0.8, 0.7):
        pred, exact = predict_design1(4.0, 6.0, g), predict_design1_exact(4.0, 6.0, g)
        res = run_scenario(scenarios_dir() / "p0_design1.toml", ["friction.fc=4.0", "friction.fs=16.7",
                                                                 f"observer.g={g}", "run.duration=40.0",
                                                                 "analysis.tail=25.0"], write=False)
        sim_x, sim_v = _tail_amplitudes(res)
        sim_T = _period(res) if sim_x > 1e-3 else math.nan
        rows3.append([f"design 1, over, g = {g:g}", pred["x_amplitude"] if pred else 0.0,
                      exact["x_amplitude"] if exact else 0.0, sim_x, pred["period"] if pred else math.nan,
                      exact["period"] if exact else math.nan, sim_T])
    runs2 = ctx.results["design2_runs"]
    for (label, ov, _a), (_label, res) in zip(DESIGN2_CASES[1:], runs2[1:], strict=True):  # design 2's runs
        k = float(ov[0].split("=")[1])
        fc = 4.0 if "friction.fc=4.0" in ov else 6.0
        pred = predict_design2(fc, 8.0, 1.0, k)
        st = res.data["/state/true"]
        drift = float(np.mean(st["v"][st["t"] >= 7.0]))
        rows3.append([f"design 2, {label}: drift (m/s)", pred["drift"], math.nan, drift, math.inf, math.nan,
                      math.nan])
    table = Table("describing_function", "P0 section 3: describing-function predictions against the simulated "
                  "response",
                  "Design 1 (compensator at 6 N Coulomb, true 4 N): predicted (velocity form, papers/p0/df.py) "
                  "and simulated limit cycle, position amplitude (m) and period (s); the DF predicts no cycle "
                  "below g = 0.688 (Fc/Fc_hat = 0.667 plus the stick band). 'exact': Tsypkin's switching "
                  "condition on the same relay loop (all harmonics, the band left out: "
                  "analysis/relay_loop.py). Design 2 (G = k/wn^2, real): the DF predicts no cycle (w = 0) "
                  "but a drift at (g Fc_hat - Fc)/(k/wn^2) while that lies outside the stick band; simulated: "
                  "the mean velocity over 7-10 s.",
                  ["case", "DF", "exact relay", "simulated", "DF period (s)", "exact relay period (s)",
                   "simulated period (s)"], rows3)
    nyquist = plot_nyquist(ctx.out / "nyquist.png", [("g = 1", 4.0, 6.0, 1.0), ("g = 0.8", 4.0, 6.0, 0.8),
                                                     ("g = 0.66", 4.0, 6.0, 0.66)],
                           "P0 section 3: Nyquist diagram of design 1 and -1/N (over-compensation)")
    d1 = [r for r in rows3 if r[0].startswith("design 1") and r[3] > 0.05]  # the cycles large enough to measure

    def worst(pred: int, sim: int) -> float:  # largest relative error of column pred against column sim
        return max(abs(r[pred] / r[sim] - 1) for r in d1)
    amp, f_df, f_exact = worst(1, 3), worst(4, 6), worst(5, 6)  # periods: the frequency ratio inverted
    return Part(files={"df": table, "nyquist": nyquist},
                checks=[("DF amplitude of the design-1 cycles, worst", amp, "< 0.20", amp < 0.20),
                        ("DF frequency of the design-1 cycles, worst", f_df, "< 0.10", f_df < 0.10),
                        ("exact relay (Tsypkin) frequency of the design-1 cycles, worst", f_exact, "< 0.10",
                         f_exact < 0.10)],
                summary={"cases": list(CASES)})


STAGES = (_design1, _design2, _describing_function)
"""P0's reproduction, stage by stage (:mod:`mjfriction.reporting.reproduction`)."""


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    """Run P0's reproductions into ``out`` (module docstring)."""
    return run_stages(out, STAGES, quick=quick, progress=progress, summary="p0_report")
