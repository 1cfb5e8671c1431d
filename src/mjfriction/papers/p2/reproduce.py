"""Every P2 reproduction in one call: tables beside the printed numbers and the figures, regenerated.

``mjfriction p2-report [--quick] [--out DIR]`` (:mod:`.cli`) runs :func:`reproduce`:

* ``identification.md/.csv``, ``eigenvalues.csv``: the fit and the compiled model's linearisation
  beside P2's printed A, B and eigenvalues (:mod:`.identification`);
* ``gains.md/.csv``: the printed K beside dlqr of the model, dlqr with the input-unit factor, and the
  spectral radius of each loop (:mod:`.design`);
* ``regulation.md/.csv``: from P2's x(0), without and with the MD compensator, with the scenarios'
  12-bit noisy sensors (mean and spread over :data:`SEEDS`), without their noise and with ideal
  sensors: limit-cycle amplitude and period of each coordinate, the largest steady-state error and the
  control energy, with the ratios P2 claims (error halved, energy / 4);
* ``printed_k.md``: the printed K as printed (diverges), with the amplifier limit (saturates), and
  with the input-unit factor (stable);
* figures titled with the figures they stand for: ``fig2.png`` (no compensation), ``fig4.png`` (cart
  velocity and estimated friction), ``fig5.png`` (with compensation), ``fig6_7.png`` (an impulse on
  the upper link without and with compensation).

The disturbance tolerance (the largest impulse survived) is a sweep:
``mjfriction sweep scenarios/p2_tolerance.toml``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...paths import scenarios_dir
from ...reporting.reproduction import Context, Part, Table, run_stages

__all__ = ["reproduce", "STAGES", "regulation_metrics", "ratio_metrics", "seed_stats", "CLAIMS", "SEEDS"]

CLAIMS = {"error_ratio": 2.0, "energy_ratio": 4.0}
"""P2 section V: 'a factor of two improvement ... in maximum steady-state errors', 'the control energy has
four times reduction' (no compensation / compensation)."""

NOISELESS = [f"sensors.{s}.noise_std=0.0" for s in ("x", "th1", "phi")]
IDEAL = NOISELESS + [f"sensors.{s}.quantization=0.0" for s in ("x", "th1", "phi")]
NOISY = "12-bit + noise"
SENSORS = ((NOISY, []), ("12-bit, no noise", NOISELESS), ("ideal", IDEAL))
"""The sensor settings of the regulation table: the scenarios' own (12-bit, 0.25 LSB noise), without the
noise, and ideal (P2's simulation model)."""
COORDS = ("x", "th1", "th2")
SEEDS = tuple(range(10))
"""The noise seeds of the noisy-sensor rows: the loop chatters under quantisation and noise, so one seed is an
anecdote (and round-off of another machine is a different anecdote); the table gives mean and spread."""


def _run(name: str, overrides=()):
    from ...run.runner import run_scenario

    return run_scenario(scenarios_dir() / f"{name}.toml", list(overrides), write=False)


def regulation_metrics(res) -> dict[str, float]:
    """Cycle amplitude/period and largest tail error of each coordinate, the control energy (from the summary)."""
    s = res.summary
    out = {"status": res.status}
    for c in COORDS:
        out[f"amplitude_{c}"] = s.get(f"cycle_amplitude_tail.{c}", math.nan)
        period = s.get(f"cycle_period_tail.{c}")  # null where the tail window cannot resolve it
        out[f"period_{c}"] = math.nan if period is None else period
        out[f"max_error_{c}"] = s.get(f"max_abs_error_tail.{c}", math.nan)
    out["control_energy"] = s.get("control_energy", math.nan)
    return out


def ratio_metrics(a: dict, b: dict) -> dict:
    """``a / b`` of two runs' :func:`regulation_metrics` (no compensation over compensation; periods nan)."""
    out = {"status": ""}
    for c in COORDS:
        out[f"amplitude_{c}"] = a[f"amplitude_{c}"] / b[f"amplitude_{c}"]
        out[f"period_{c}"] = math.nan
        out[f"max_error_{c}"] = a[f"max_error_{c}"] / b[f"max_error_{c}"]
    out["control_energy"] = a["control_energy"] / b["control_energy"]
    return out


def seed_stats(ms: list[dict]) -> tuple[dict, dict]:
    """Mean and sample standard deviation, key by key, of several runs' metrics (nan where any is nan)."""
    keys = [k for k in ms[0] if k != "status"]
    arr = {k: np.array([m[k] for m in ms], float) for k in keys}
    return ({k: float(np.mean(v)) for k, v in arr.items()},
            {k: float(np.std(v, ddof=1)) if len(v) > 1 else math.nan for k, v in arr.items()})


def _banded(ax, t, y, label: str, bins: int = 400, **kw) -> None:
    """A signal that switches faster than the plot resolves (friction, a compensator's command): its mean per
    bin as a line and its min-max per bin as a band, instead of a solid block of ink."""
    t, y = np.asarray(t), np.asarray(y)
    if len(t) <= 2 * bins:
        ax.plot(t, y, lw=0.8, label=label, **kw)
        return
    edges = np.linspace(0, len(t), bins + 1).astype(int)
    tc = np.array([t[a:b].mean() for a, b in zip(edges[:-1], edges[1:], strict=True)])
    parts = [y[a:b] for a, b in zip(edges[:-1], edges[1:], strict=True)]
    line, = ax.plot(tc, [p.mean() for p in parts], lw=1.0, label=f"{label} (mean per {t[-1] / bins:.2g} s)", **kw)
    ax.fill_between(tc, [p.min() for p in parts], [p.max() for p in parts], color=line.get_color(), alpha=0.2,
                    lw=0, label=f"{label} (min-max)")


def _traces(runs: list[tuple[str, object]], path: Path, title: str, signals=("x", "th1", "th2")) -> Path:
    from ...analysis.plots import save_figure, subplots

    units = {"x": "m", "th1": "rad", "th2": "rad"}
    fig, ax = subplots(len(signals) + 1, 1, figsize=(8, 1.9 * (len(signals) + 1) + 0.6), sharex=True)
    for label, res in runs:
        st, u = res.data["/state/true"], res.data["/command"]
        for a, n in zip(ax[:-1], signals, strict=True):
            a.plot(st["t"], st[n], lw=0.9, label=label)
            a.set_ylabel(f"{n} ({units[n]})")
        _banded(ax[-1], u["t"], u["u"], label)
    ax[-1].set_ylabel("u (V)")
    ax[-1].set_xlabel("time (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=8, loc="upper right")
    return save_figure(fig, path, title)


def _fig4(res, path: Path, title: str) -> Path:
    from ...analysis.plots import save_figure, subplots

    st, est, fr = res.data["/state/true"], res.data["/friction/estimate"], res.data["/friction/true"]
    fig, ax = subplots(3, 1, figsize=(8, 6.6))
    ax[0].plot(st["t"], st["v"], lw=0.8, label="true cart velocity v")
    ax[0].plot(est["t"], est["v_hat"], lw=0.8, label="estimate v_hat (prefiltered differences)")
    ax[0].set_ylabel("cart velocity (m/s)")
    _banded(ax[1], fr["t"], fr["cart_slide"], "true cart friction")
    _banded(ax[1], est["t"], est["F_hat"], "compensator F_hat (MD model, eq. 9)")
    ax[1].set_ylabel("friction (N)")
    t0 = float(st["t"][-1]) - 0.5  # the last half second at full resolution: the switching itself
    w_fr, w_est = fr["t"] >= t0, est["t"] >= t0
    ax[2].step(fr["t"][w_fr], fr["cart_slide"][w_fr], where="post", lw=0.8, label="true cart friction")
    ax[2].step(est["t"][w_est], est["F_hat"][w_est], where="post", lw=0.8, label="F_hat")
    ax[2].set_ylabel("friction (N),\nlast 0.5 s")
    ax[2].set_xlabel("time (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    return save_figure(fig, path, title)


def _identification(ctx: Context) -> Part:
    """The identification (fit, the compiled model's linearisation)."""
    from ...plants import Pendulum, PendulumParams
    from . import identification

    ctx.progress("P2: identification (fit, compiled model's linearisation)")
    identification.main(["--out", str(ctx.out), "--quiet"])
    with Pendulum(PendulumParams(), {}) as p:  # closed: a plant left open keeps its callbacks installed
        ctx.results["A"], ctx.results["B"] = p.linearization()
    return Part(files={"identification": ctx.out / "identification.md"})


def _gains(ctx: Context) -> Part:
    """Eq. (5): the LQR gains beside the printed K."""
    from .design import report as design_report

    ctx.progress("P2: LQR gains beside the printed K")
    g = ctx.results["gains"] = design_report(ctx.results["A"], ctx.results["B"])
    names = ("x", "th1", "th2", "x_d", "th1_d", "th2_d")
    rows = [["P2 printed (eq. 5)", *g["K_printed"], g["radius_printed_K_on_model"]],
            ["dlqr(Q, R), compiled model", *g["K_dlqr_model"], g["radius_dlqr_on_model"]],
            ["dlqr(Q, R), printed A, B", *g["K_dlqr_printed_model"], math.nan],
            [f"dlqr(Q, R), B x gamma = {g['gamma']:.4f}", *g["K_dlqr_gamma"], math.nan],
            [f"printed K x gamma = {g['gamma']:.4f}", *(g["gamma"] * g["K_printed"]),
             g["radius_printed_K_scaled_on_model"]]]
    table = Table("gains", "P2 eq. (5): the printed LQR gain beside the compiled model's",
                  f"The printed K on the printed A, B: spectral radius {g['radius_printed_K_on_printed_model']:.4f} "
                  f"(unstable). The input-unit factor gamma = {g['gamma']:.4f} fits dlqr(A, gamma B) to the printed "
                  f"K (largest entry error {100 * g['K_gamma_max_rel_error']:.0f} %, at K_x_d); the printed K times "
                  "gamma is stable on the model.",
                  ["gain", *[f"K_{n}" for n in names], "spectral radius (T = 8 ms, model)"], rows)
    return Part(files={"gains": table}, checks=[
        ("printed K on its own model (P2 eq. 5): spectral radius", g["radius_printed_K_on_model"], "< 1 (stable)",
         g["radius_printed_K_on_model"] < 1.0),
        ("dlqr of the model: spectral radius", g["radius_dlqr_on_model"], "< 1", g["radius_dlqr_on_model"] < 1.0)])


def _regulation(ctx: Context) -> Part:
    """Figs. 2 and 5's numbers: regulation without and with the MD compensator, over seeds with the noisy
    sensors, against P2's claims."""
    ctx.progress(f"P2: regulation without and with the MD compensator (12-bit + noise over {len(SEEDS)} seeds, "
                 "12-bit, ideal sensors)")
    reg, table, spread = {}, [], {}

    def row(sensors, label, status, m):
        return [sensors, label, status, *[m[f"amplitude_{c}"] for c in COORDS], *[m[f"period_{c}"] for c in COORDS],
                *[m[f"max_error_{c}"] for c in COORDS], m["control_energy"]]

    for sensors, extra in SENSORS:
        seeds = SEEDS if sensors == NOISY else (None,)
        per = {"none": [], "MD": []}
        for seed in seeds:
            for name, label in (("p2_lqr", "none"), ("p2_md", "MD")):
                res = _run(name, [*extra, *([f"run.seed={seed}"] if seed is not None else [])])
                per[label].append((res, regulation_metrics(res)))
        ratios = [ratio_metrics(a, b) for (_, a), (_, b) in zip(per["none"], per["MD"], strict=True)]
        if seed is None:
            for label in ("none", "MD"):
                reg[(sensors, label)] = per[label][0]
                table.append(row(sensors, label, per[label][0][1]["status"], per[label][0][1]))
            table.append(row(sensors, "none / MD", "", ratios[0]))
            continue
        tag = f"{sensors} (mean of {len(seeds)} seeds)"
        for label in ("none", "MD"):
            reg[(sensors, label)] = per[label][0]  # seed 0's run: the figures
            mean, std = seed_stats([m for _, m in per[label]])
            status = "ok" if all(m["status"] == "ok" for _, m in per[label]) else "some diverged"
            table.append(row(tag, label, status, mean))
            table.append(row(f"{sensors} (std over {len(seeds)} seeds)", label, "", std))
        mean, std = seed_stats(ratios)
        spread = {"mean": mean, "std": std, "per_seed": ratios}
        table.append(row(tag, "none / MD", "", mean))
        table.append(row(f"{sensors} (std over {len(seeds)} seeds)", "none / MD", "", std))
    table.append(["P2 claim", "none / MD", "", math.nan, math.nan, math.nan, math.nan, math.nan, math.nan,
                  CLAIMS["error_ratio"], CLAIMS["error_ratio"], CLAIMS["error_ratio"], CLAIMS["energy_ratio"]])
    regulation = Table(
        "regulation", "P2 Figs. 2 and 5: regulation from x(0) = [0.15 0 0 0 0 0], without and with the MD compensator",
        "Over the last half of each run (m for x, rad for th1, th2; a period the half cannot resolve is -). "
        f"With the noisy sensors one seed is an anecdote: mean and standard deviation over seeds "
        f"{SEEDS[0]}-{SEEDS[-1]} (the ratios are per seed, then averaged). P2 claims the compensator halves "
        "the maximum steady-state error and cuts the control energy four times (last row).",
        ["sensors", "compensation", "status", *[f"cycle amplitude {c}" for c in COORDS],
         *[f"cycle period {c} (s)" for c in COORDS], *[f"max steady error {c}" for c in COORDS],
         "control energy (V^2 s)"], table)
    ctx.results["regulation"] = reg
    err = min(spread["mean"][f"max_error_{c}"] for c in COORDS)
    energy = spread["mean"]["control_energy"]
    checks = [(f"MD compensation: max steady error ratio none/MD, worst coordinate, mean of {len(SEEDS)} seeds",
               err, f">= {CLAIMS['error_ratio']:g} (P2's claim)", err >= CLAIMS["error_ratio"]),
              (f"MD compensation: control energy ratio none/MD, mean of {len(SEEDS)} seeds", energy,
               f">= {CLAIMS['energy_ratio']:g} (P2's claim)", energy >= CLAIMS["energy_ratio"])]
    return Part(files={"regulation": regulation}, checks=checks,
                summary={"regulation": {f"{s}/{c}": m for (s, c), (_r, m) in reg.items()}, "noisy_ratios": spread,
                         "gamma": ctx.results["gains"]["gamma"]})


def _regulation_figures(ctx: Context) -> Part:
    """Figs. 2, 4 and 5: seed 0's noisy regulation without and with the compensator."""
    out, reg = ctx.out, ctx.results["regulation"]
    res_lqr, res_md = reg[("12-bit + noise", "none")][0], reg[("12-bit + noise", "MD")][0]
    files = {"fig2": _traces([("no compensation", res_lqr)], out / "fig2.png",
                             "P2 Fig. 2: closed-loop behaviour with Coulomb and viscous friction (no compensation)"),
             "fig4": _fig4(res_md, out / "fig4.png", "P2 Fig. 4: cart velocity and estimated friction, T = 8 ms"),
             "fig5": _traces([("MD compensation", res_md)], out / "fig5.png",
                             "P2 Fig. 5: regulation with friction compensation based on the MD model, T = 8 ms")}
    captions = {
        "fig2.png": "One seed of the 12-bit, noisy regulation without compensation: the cart and both links settle "
                    "into a friction-limited residual oscillation (compare the scale of fig5.png).",
        "fig4.png": "The cart velocity and the MD observer's friction estimate on the same run: the estimate "
                    "switches with the velocity's sign at the 8 ms control period.",
        "fig5.png": "The same start with the MD compensator: the table above gives the steady errors and the "
                    "control energy over seeds against P2's claims."}
    return Part(files=files, captions=captions)


def _printed_k(ctx: Context) -> Part:
    """Eq. (5)'s printed K on the identified pendulum: as printed, with the amplifier limit, scaled."""
    g = ctx.results["gains"]
    ctx.progress("P2: the printed K (as printed, with the amplifier limit, with the input-unit factor)")
    pk = _run("p2_printed_k", [])
    pk_sat = _run("p2_printed_k", ["plant.u_max=10.0"])
    pk_scaled = _run("p2_printed_k_scaled", [])
    u = pk_sat.data["/command"]["u"]
    sat = float(np.mean(np.abs(u) >= 10.0 - 1e-9))
    pk_note = (pk.message or "-").replace("|", "\\|")  # a table cell
    lines = ["# P2 eq. (5): the printed K on the identified pendulum", "",
             "| case | status | note |", "|---|---|---|",
             f"| printed K, no amplifier limit | {pk.status} | {pk_note} |",
             f"| printed K, +-10 V amplifier | {pk_sat.status} | command saturated {100 * sat:.0f} % of the time "
             f"(a bounded bang-bang oscillation) |",
             f"| printed K x gamma = {g['gamma']:.4f} | {pk_scaled.status} | largest steady error "
             f"x {pk_scaled.summary.get('max_abs_error_tail.x', math.nan):.3g} m, th2 "
             f"{pk_scaled.summary.get('max_abs_error_tail.th2', math.nan):.3g} rad |"]
    (ctx.out / "printed_k.md").write_text("\n".join(lines) + "\n")
    return Part(files={"printed_k": ctx.out / "printed_k.md"},
                summary={"printed_k": {"unlimited": pk.status, "saturated_fraction": sat, "scaled": pk_scaled.status}})


def _disturbance(ctx: Context) -> Part:
    """Figs. 6-7: an upper-link impulse without and with compensation."""
    ctx.progress("P2: an upper-link impulse without and with compensation")
    d0 = _run("p2_disturbance", ["observer.type=none"])
    d1 = _run("p2_disturbance")
    fig = _traces([("no compensation (Fig. 6)", d0), ("MD compensation (Fig. 7)", d1)], ctx.out / "fig6_7.png",
                  "P2 Figs. 6-7: response to an upper-link impulse of 0.03 N·s at t = 4 s, without and with "
                  "friction compensation")
    return Part(files={"fig6_7": fig},
                captions={"fig6_7.png": "An upper-link impulse at t = 4 s: both loops recover; the compensated one "
                                        "returns closer to the origin."},
                summary={"disturbance_0.03": {"none": d0.status, "md_dahl": d1.status}})


STAGES = (_identification, _gains, _regulation, _regulation_figures, _printed_k, _disturbance)
"""P2's reproduction, stage by stage (:mod:`mjfriction.reporting.reproduction`)."""


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    """Run P2's reproductions into ``out`` (see the module docstring). ``quick`` is the full form: the 20 s
    runs take about 12 s in all, and 10 s ones (tried) end before the steady state P2's ratios are about (the
    error ratio 0.69 against 0.36 over 20 s)."""
    return run_stages(out, STAGES, quick=quick, progress=progress, summary="p2_report")
