"""P0's sweep report: the map of describing-function-predicted against simulated limit cycles (design 1)."""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["p0_map", "p0_map_k", "CYCLE", "DRIFT"]

CYCLE = 1e-3
"""m: a simulated oscillation of the position larger than this (half peak-to-peak over the tail) is a limit cycle."""

DRIFT = 0.01
"""m/s: a simulated mean velocity over the tail above half the stick band (0.02 m/s) is a drift."""


def p0_map(rows: list[dict], sweep, out: Path) -> dict[str, Path]:
    """map.csv/.md (predicted and simulated amplitude per point, disagreements marked) and map.png."""
    from ...analysis.plots import save_figure, subplots
    from .df import predict_design1

    fc_hat = 6.0  # the compensator's Coulomb level in scenarios/p0_design1.toml
    table = []
    for r in rows:
        if r["status"] != "ok":
            continue
        fc, g = float(r["friction.fc"]), float(r["observer.g"])
        pred = predict_design1(fc, fc_hat, g)
        a_pred = pred["x_amplitude"] if pred else 0.0
        a_sim = float(r["cycle_amplitude_tail"])
        p_cycle, s_cycle = a_pred > CYCLE, a_sim > CYCLE
        verdict = ("both" if p_cycle and s_cycle else "DF only" if p_cycle else "simulation only" if s_cycle
                   else "neither")
        table.append([fc, g, 100 * (fc / fc_hat - 1), a_pred, a_sim, verdict])
    header = ["true Fc (N)", "g", "true vs compensator (%)", "predicted amplitude (m)", "simulated amplitude (m)",
              "limit cycle"]
    csv_path, md_path = out / "map.csv", out / "map.md"
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(table)

    def fmt(c):
        return f"{c:.4g}" if isinstance(c, float) else str(c)
    agree = sum(r[-1] in ("both", "neither") for r in table)
    md = ["# P0 section 3: predicted against simulated limit cycles (design 1)", "",
          f"A limit cycle: position amplitude > {CYCLE * 1e3:g} mm. The describing function (velocity form, "
          f"papers/p0/df.py) and the simulation agree on {agree} of {len(table)} points; disagreements are marked.",
          "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(("**" + c + "**") if (i == 5 and c not in ("both", "neither")) else fmt(c)
                             for i, c in enumerate(r)) + " |" for r in table]
    md_path.write_text("\n".join(md) + "\n")
    fig, ax = subplots(figsize=(6.6, 4.4))
    styles = {"both": ("o", "tab:red"), "neither": ("s", "tab:green"), "DF only": ("^", "k"),
              "simulation only": ("v", "tab:purple")}
    for verdict, (marker, color) in styles.items():
        pts = [r for r in table if r[-1] == verdict]
        if pts:
            ax.scatter([r[1] for r in pts], [r[2] for r in pts], marker=marker, c=color, s=50, label=verdict)
    gs = [0.45 + 0.01 * i for i in range(80)]
    ax.plot(gs, [100 * (g * fc_hat / fc_hat - 1) for g in gs], "k:", lw=0.8, label="g Fc_hat = Fc (DF boundary, "
                                                                                   "band aside)")
    ax.set_xlabel("compensator gain g")
    ax.set_ylabel("true Coulomb level vs the compensator's (%)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    png = save_figure(fig, out / "map.png", sweep.info.figure or "P0 limit-cycle map", fontsize=9)
    return {"map_csv": csv_path, "map_md": md_path, "map_png": png}


def p0_map_k(rows: list[dict], sweep, out: Path) -> dict[str, Path]:
    """map_k.csv/.md: design 2's predicted drift (or none) against the simulated mean velocity and oscillation."""
    from .df import predict_design2

    table = []
    for r in rows:
        if r["status"] != "ok":
            continue
        fc_hat, k = float(r["observer.fc"]), float(r["controller.k"])
        drift = predict_design2(6.0, fc_hat, 1.0, k)["drift"]
        v_mean, v_ptp = float(r["velocity_mean_tail"]), float(r["velocity_ptp_tail"])
        sim_drift = abs(v_mean) > DRIFT
        chatter = not sim_drift and v_ptp > DRIFT
        verdict = ("drift, as predicted" if drift and sim_drift else "drift predicted, none simulated" if drift
                   else "drift simulated, none predicted" if sim_drift
                   else "chatter of the sampled loop (no DF cycle)" if chatter else "at rest, as predicted")
        table.append([k, 100 * (fc_hat / 6.0 - 1), drift, v_mean, v_ptp, verdict])
    header = ["k", "over-compensation (%)", "predicted drift (m/s)", "simulated mean velocity (m/s)",
              "simulated velocity peak-to-peak (m/s)", "verdict"]
    with open(out / "map_k.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(table)

    def fmt(c):
        return f"{c:.4g}" if isinstance(c, float) else str(c)
    md = ["# P0 section 3, design 2: predicted against simulated response over k and the over-compensation", "",
          "Design 2's linear part is real (k/wn^2): the describing function predicts no limit cycle (w = 0) and a "
          "drift at (Fc_hat - Fc)/(k/wn^2) where that lies outside the stick band. Disagreements are marked.", "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(("**" + c + "**") if (i == 5 and "as predicted" not in c) else fmt(c)
                             for i, c in enumerate(r)) + " |" for r in table]
    (out / "map_k.md").write_text("\n".join(md) + "\n")
    return {"map_k_csv": out / "map_k.csv", "map_k_md": out / "map_k.md"}
