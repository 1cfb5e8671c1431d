"""Every P3 reproduction in one call (``mjfriction p3-report [--out DIR]``).

* ``transfer_function.md``: eq. (1.2)'s coefficients from the parameters beside those of the compiled
  model's linearisation (python-control ``ss2tf``);
* ``frf.md/.csv``, ``frf.png``: the simulated random-input FRF (:mod:`.frf`) beside the model, with the
  largest magnitude and phase differences over 0.5-20 Hz;
* ``gains.md``: pole placement (all poles at -10) on the chosen plant beside P3's printed K and the
  closed-loop poles the printed K gives on it;
* ``spr.md``, ``spr_region.png``: the (L1, L2) region where the observer's error dynamics are SPR, and
  the simulated error at points on both sides of its boundary (:mod:`.observer_region`);
* ``positioning.md``, ``fig4_2.png``: the positioning task to 0 rad without and with compensation;
* ``chattering.md/.csv``, ``fig4_3.png``: the smooth move with quantised, noisy encoders: sign changes of
  the compensation per second and the RMS of the control at rest, for the reduced-order observer (P3),
  the full-order observer alone and with the compensation band (the fix).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ...paths import scenarios_dir
from ...reporting.reproduction import Context, Part, Table, run_stages
from ...reporting.tables import markdown_table

__all__ = ["reproduce", "STAGES", "K_PRINTED", "SPR_POINTS", "chattering_metrics"]

K_PRINTED = np.array([-27.2857, 27.2857, 0.0070, -0.0077])
"""P3 section 2.1 (OCR; its first two entries cancel)."""

SPR_POINTS = ((100.0, 100.0), (-2.5, 0.0), (-3.5, 0.0), (-2.833, 2.0), (-3.833, 2.0))
"""Observer gains (L1, L2) simulated: the shipped ones, and pairs 0.5 1/s inside and outside the boundary."""


def _run(name: str, overrides=()):
    from ...run.runner import run_scenario

    return run_scenario(scenarios_dir() / f"{name}.toml", list(overrides), write=False)


def chattering_metrics(res) -> dict[str, float]:
    """At rest (the tail window): sign changes of F_hat per second, RMS and standard deviation of u, error of q1."""
    u = res.data["/command"]
    w = u["t"] >= u["t"][-1] - res.scenario.analysis.tail
    return {"sign_changes_per_s": res.summary["friction_estimate_sign_changes_per_s_tail"],
            "u_rms": res.summary["command_rms_tail"], "u_std": float(np.std(u["u"][w])),
            "error_q1": res.summary["max_abs_error_tail.q1"], "error_q2": res.summary["max_abs_error_tail.q2"]}


def _plot_runs(runs, path, title, est=True):
    from ...analysis.plots import save_figure, subplots

    rows = 4 if est else 3
    fig, ax = subplots(rows, 1, figsize=(8, 2.0 * rows + 0.6), sharex=True)
    for label, res in runs:
        st, u = res.data["/state/true"], res.data["/command"]
        ax[0].plot(st["t"], st["q1"], lw=1.0, label=f"q1, {label}")
        ax[1].plot(st["t"], st["q2"], lw=1.0, label=f"q2, {label}")
        ax[2].plot(u["t"], u["u"], lw=0.6, label=label)
        if est and "/friction/estimate" in res.data.signals:
            e = res.data["/friction/estimate"]
            ax[3].plot(e["t"], e["F_hat"], lw=0.6, label=label)
    ref = runs[0][1].data.signals.get("/reference")
    if ref is not None:
        ax[0].plot(ref["t"], ref["q1_d"], "k--", lw=0.8, label="reference")
    for a, lab in zip(ax, ("q1 (rad)", "q2 (rad)", "u (V)", "F_hat (N·m)"), strict=True):
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="best")
    ax[-1].set_xlabel("time (s)")
    return save_figure(fig, path, title)


def _plot_frf(frf, Hm, path):
    from ...analysis.plots import save_figure, subplots

    sel = frf.f > 0
    fig, ax = subplots(2, 1, figsize=(7, 5), sharex=True)
    ax[0].semilogx(frf.f[sel], 20 * np.log10(np.abs(frf.H[sel])), lw=0.8, label="simulated FRF (random input)")
    ax[0].semilogx(frf.f[sel], 20 * np.log10(np.abs(Hm[sel])), "k--", lw=1.0, label="eq. (1.2), compiled model")
    ax[1].semilogx(frf.f[sel], np.degrees(np.unwrap(np.angle(frf.H[sel]))), lw=0.8)
    ax[1].semilogx(frf.f[sel], np.degrees(np.unwrap(np.angle(Hm[sel]))), "k--", lw=1.0)
    ax[0].set_ylabel("|H| (dB rad/V)")
    ax[1].set_ylabel("phase (deg)")
    ax[1].set_xlabel("frequency (Hz)")
    ax[0].legend(fontsize=8)
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.set_xlim(0.1, 100)
    return save_figure(fig, path, "P3 Figs. 1.3-1.4: FRF measurement and fitted H(s), u -> q1")


def _transfer_function(ctx: Context) -> Part:
    """Eq. (1.2)'s coefficients from the parameters beside the compiled model's linearisation."""
    import control

    from ...plants import Rotor, RotorParams
    from ...plants.rotor import transfer_function

    params = ctx.results["params"] = RotorParams()
    with Rotor(params, {}) as p:
        A, B = ctx.results["A"], ctx.results["B"] = p.linearization()
    ctx.progress("P3: eq. (1.2) from the compiled model")
    num, den = transfer_function(params)
    tf = control.ss2tf(control.ss(A, B.reshape(-1, 1), np.array([[1.0, 0, 0, 0]]), 0.0))
    mn, md = np.asarray(tf.num[0][0], float), np.asarray(tf.den[0][0], float)
    mn = np.concatenate([np.zeros(len(md) - len(mn)), mn]) / md[0]
    md = md / md[0]
    en, ed = np.concatenate([np.zeros(len(den) - len(num)), num]) / den[0], den / den[0]
    rows = [[f"s^{4 - i}", en[i], mn[i], ed[i], md[i]] for i in range(5)]
    (ctx.out / "transfer_function.md").write_text("\n".join(
        ["# P3 eq. (1.2): u -> q1, monic denominator", ""] +
        markdown_table(["power", "numerator, eq. (1.2)", "numerator, model", "denominator, eq. (1.2)",
                        "denominator, model"], rows)) + "\n")
    return Part(files={"transfer_function": ctx.out / "transfer_function.md"})


def _frf(ctx: Context) -> Part:
    """Section 1.2: the simulated random-input FRF against the model."""
    from . import frf as frf_mod

    out = ctx.out
    ctx.progress("P3: the random-input FRF experiment")
    frf = frf_mod.measure(duration=240.0, nperseg=1 << 15)
    cmp = frf_mod.compare(frf)
    Hm = frf_mod.model_response(np.where(frf.f > 0, frf.f, 1e-3))
    with open(out / "frf.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["f_hz", "measured_abs", "measured_deg", "model_abs", "model_deg", "coherence"])
        for i in range(1, len(frf.f)):
            w.writerow([frf.f[i], abs(frf.H[i]), np.degrees(np.angle(frf.H[i])), abs(Hm[i]),
                        np.degrees(np.angle(Hm[i])), frf.coherence[i]])
    (out / "frf.md").write_text(
        "# P3 section 1.2: simulated FRF against the model\n\n"
        f"Over {cmp['band_hz'][0]}-{cmp['band_hz'][1]} Hz ({cmp['points']} points): largest magnitude difference "
        f"{cmp['max_abs_db']:.3f} dB, largest phase difference {cmp['max_abs_deg']:.2f} degrees, lowest coherence "
        f"{cmp['min_coherence']:.3f}.\n")
    return Part(files={"frf": _plot_frf(frf, Hm, out / "frf.png")}, summary={"frf": cmp}, checks=[
        ("simulated FRF against eq. (1.2), magnitude", cmp["max_abs_db"], "< 1 dB", cmp["max_abs_db"] < 1.0),
        ("simulated FRF against eq. (1.2), phase", cmp["max_abs_deg"], "< 5 deg", cmp["max_abs_deg"] < 5.0)])


def _gains(ctx: Context) -> Part:
    """Section 2.1: pole placement (all poles at -10) beside the printed K."""
    from ...design.linear import place_poles

    A, B, params = ctx.results["A"], ctx.results["B"], ctx.results["params"]
    ctx.progress("P3: pole placement beside the printed K")
    K = place_poles(A, B, [-10.0] * 4)
    eig_printed = np.linalg.eigvals(A - np.outer(B, K_PRINTED))
    (ctx.out / "gains.md").write_text("\n".join(
        ["# P3 section 2.1: state feedback, all poles at -10", ""] +
        markdown_table(["gain", "K1 (V/rad)", "K2 (V/rad)", "K3 (V·s/rad)", "K4 (V·s/rad)"],
                       [["P3 printed (OCR)", *K_PRINTED], ["pole placement, chosen plant", *K]]) +
        ["", "Closed-loop poles of the printed K on the chosen plant: "
         + ", ".join(f"{z.real:.3g}{z.imag:+.3g}j" for z in eig_printed)
         + f". Pole placement gives K1 + K2 = {K[0] + K[1]:.4g} V/rad: the static stiffness "
         f"{params.Km * (K[0] + K[1]):.3g} N·m/rad = 10^4 J1 J2/k1 against the free rotor, so K1 ~ -K2 is what "
         "four poles at -10 give a lightly coupled pair; the printed entries cancel exactly (0 static stiffness), "
         "which pole placement cannot give on any plant with k1 > 0."]) + "\n")
    return Part(files={"gains": ctx.out / "gains.md"},
                summary={"K": K.tolist(), "K_printed_poles": [str(z) for z in eig_printed]})


def _spr(ctx: Context) -> Part:
    """Chapter 3: the observer gains' SPR region and the simulated error dynamics on both sides of it."""
    from ...analysis.spr import spr_2x2
    from .observer_region import error_matrix, error_run, plot_region

    A = ctx.results["A"]
    ctx.progress("P3: the SPR region and the simulated error dynamics")
    rows, points = [], []
    for L1, L2 in SPR_POINTS:
        inside = spr_2x2(*error_matrix(A, L1, L2).ravel())
        _t, e_lin = error_run(L1, L2, duration=8.0, fc=0.0)
        _t, e_nl = error_run(L1, L2, duration=8.0, w0=(60.0, -30.0))
        rows.append([L1, L2, "inside" if inside else "outside", e_lin[-1] / e_lin[0], e_nl[-1] / e_nl[0]])
        points.append((L1, L2, f"({L1:g}, {L2:g})", inside))
    (ctx.out / "spr.md").write_text("\n".join(
        ["# P3 chapter 3: observer gains and the error dynamics", "",
         "The linear part of the error dynamics is SPR iff -(a + d) > 0 and ad - bc > 0 (a = A22[0,0] - L1, "
         "d = A22[1,1] - L2). Simulated: |e(8 s)|/|e(0)| with the rotor started at (2, -1) rad/s and no "
         "friction (the linear part alone), and started at (60, -30) rad/s with the Coulomb friction and "
         "its compensation on the estimate (the passive feedback).", ""]
        + markdown_table(["L1 (1/s)", "L2 (1/s)", "SPR", "error ratio, linear", "error ratio, with friction"], rows))
        + "\n")
    region = Path(plot_region(A, ctx.out / "spr_region.png", "P3 Fig. 3.3: observer gains for which the error "
                              "dynamics' linear part is SPR (shaded)", points))
    return Part(files={"spr_region": region, "spr": ctx.out / "spr.md"},
                summary={"spr": [dict(zip(["L1", "L2", "spr", "linear", "friction"], r, strict=True)) for r in rows]})


def _positioning(ctx: Context) -> Part:
    """Fig. 4.2: the positioning task to 0 rad without and with compensation."""
    ctx.progress("P3: the positioning task without and with compensation")
    r0, r1 = _run("p3_position", ["observer.fc=0.0"]), _run("p3_position")
    e0, e1 = r0.summary["max_abs_error_tail.q1"], r1.summary["max_abs_error_tail.q1"]
    (ctx.out / "positioning.md").write_text("\n".join(
        ["# P3 Fig. 4.2: positioning task to 0 rad from 0.5 rad (ideal encoders)", ""] +
        markdown_table(["compensation", "steady error q1 (rad)", "steady error q2 (rad)"],
                       [["none", e0, r0.summary["max_abs_error_tail.q2"]],
                        ["Coulomb, on the observer's velocity", e1, r1.summary["max_abs_error_tail.q2"]]]) +
        ["", f"Reduction factor (q1): {e0 / e1:.3g}."]) + "\n")
    fig = _plot_runs([("no compensation", r0), ("compensation", r1)], ctx.out / "fig4_2.png",
                     "P3 Fig. 4.2: simulation results; positioning task to 0 radians")
    return Part(files={"positioning": ctx.out / "positioning.md", "fig4_2": fig},
                checks=[("positioning error, no compensation / compensation", e0 / e1, ">= 5", e0 / e1 >= 5.0)],
                summary={"positioning": {"none": e0, "compensated": e1, "factor": e0 / e1}})


def _chattering(ctx: Context) -> Part:
    """Fig. 4.3: the smooth move with quantised, noisy encoders, P3's observer and the fix."""
    ctx.progress("P3: the smooth move with quantised, noisy encoders (chattering) and the fix")
    cases = [("reduced-order observer (P3)", _run("p3_move")),
             ("full-order observer", _run("p3_move_full", ["observer.band=0.0"])),
             ("full-order observer + 0.02 rad/s band (the fix)", _run("p3_move_full"))]
    chat = [(label, chattering_metrics(res)) for label, res in cases]
    hdr = ["observer", "sign changes of F_hat per s", "RMS u (V)", "std u (V)", "steady error q1 (rad)",
           "steady error q2 (rad)"]
    table = [
        [label, m["sign_changes_per_s"], m["u_rms"], m["u_std"], m["error_q1"], m["error_q2"]] for label, m in chat
    ]
    fig = _plot_runs([(label.split(" (")[0], res) for label, res in cases[::2]], ctx.out / "fig4_3.png",
                     "P3 Fig. 4.3: practical results, smooth move 0 -> 1 rad (with the fix)")
    fix = dict(chat)["full-order observer + 0.02 rad/s band (the fix)"]
    red = dict(chat)["reduced-order observer (P3)"]
    return Part(files={"chattering": Table("chattering", "P3 Fig. 4.3: chattering at rest after a smooth 0 -> 1 rad "
                                           "move", "Encoders of 8000 counts per revolution with 0.5 count of noise; "
                                           "at rest = the last 2 s.", hdr, table), "fig4_3": fig},
                checks=[("chattering at rest: the fix lowers the u RMS", fix["u_rms"] / red["u_rms"], "< 1",
                         fix["u_rms"] < red["u_rms"])],
                summary={"chattering": dict(chat)})


STAGES = (_transfer_function, _frf, _gains, _spr, _positioning, _chattering)
"""P3's reproduction, stage by stage (:mod:`mjfriction.reporting.reproduction`)."""


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    """Run P3's reproductions into ``out`` (module docstring). ``quick`` is the full form: the 240 s FRF takes
    about 3 s, and a 120 s one (tried) misses eq. (1.2) by 1.8 dB against 0.35 dB."""
    return run_stages(out, STAGES, quick=quick, progress=progress, summary="p3_report")
