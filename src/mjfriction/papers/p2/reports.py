"""P2's sweep report: the largest upper-link impulse the loop survives (Figs. 6-7), without and with compensation."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

__all__ = ["p2_tolerance", "tolerance"]

VARIANTS = {"none": "LQR, no compensation (Fig. 6)", "md_dahl": "LQR + MD compensator (Fig. 7)"}


def tolerance(rows: list[dict]) -> dict[str, dict]:
    """Per observer type: the largest impulse below which every swept impulse survived, the largest that
    survived at all, and the smallest that was lost (N·s); a run survives when its status is ``ok``."""
    out = {}
    kinds = {r["observer.type"] for r in rows}
    for kind in [k for k in VARIANTS if k in kinds] + sorted(kinds - set(VARIANTS)):
        runs = sorted(
            (float(r["disturbance.impulse"]), r["status"] == "ok") for r in rows if r["observer.type"] == kind
        )
        lost = [j for j, ok in runs if not ok]
        first_lost = min(lost) if lost else math.inf
        kept = [j for j, ok in runs if ok and j < first_lost]
        out[kind] = {"largest_survived_below_first_loss": max(kept) if kept else math.nan,
                     "largest_survived": max((j for j, ok in runs if ok), default=math.nan),
                     "smallest_lost": first_lost if lost else math.nan, "runs": runs}
    return out


def p2_tolerance(rows: list[dict], sweep, out: Path) -> dict[str, Path]:
    """tolerance.csv/.md (beside P2's claim) and tolerance.png (survival against the impulse)."""

    from ...analysis.plots import subplots

    tol = tolerance(rows)
    header = ["compensation", "largest impulse survived, all below survived (N·s)", "largest survived (N·s)",
              "smallest lost (N·s)"]
    table = [[VARIANTS.get(k, k), v["largest_survived_below_first_loss"], v["largest_survived"], v["smallest_lost"]]
             for k, v in tol.items()]
    csv_path, md_path = out / "tolerance.csv", out / "tolerance.md"
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(table)
    a = tol.get("none", {}).get("largest_survived_below_first_loss", math.nan)
    b = tol.get("md_dahl", {}).get("largest_survived_below_first_loss", math.nan)
    md = ["# P2 Figs. 6-7: maximum tolerable upper-link disturbance", "",
          "An impulse along +x on the upper link's centre of mass during one 8 ms period at t = 4 s; a run is "
          "lost when |th1| or |th2| passes 0.5 rad. P2: with the compensator the disturbance tolerance is "
          "'not deteriorated' (Figs. 6-7, sizes not given).", "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(c if isinstance(c, str) else ("-" if math.isnan(c) else f"{c:.4g}") for c in r) + " |"
           for r in table]
    md += ["", f"Measured: with compensation / without = {b / a:.3g}" if a > 0 else "",
           "(claim holds: not worse)" if a > 0 and b >= a else "(claim does not hold here)" if a > 0 else ""]
    md_path.write_text("\n".join(md) + "\n")
    fig, ax = subplots(figsize=(7, 3.2))
    for i, (k, v) in enumerate(tol.items()):
        j = np.array([x for x, _ in v["runs"]])
        ok = np.array([float(s) for _, s in v["runs"]])
        ax.step(j, ok + 0.04 * i, where="mid", label=VARIANTS.get(k, k))
    ax.set_xlabel("impulse on the upper link (N·s)")
    ax.set_ylabel("survived (1) / lost (0)")
    ax.set_yticks([0, 1])
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(sweep.info.figure or "P2 Figs. 6-7", fontsize=9)
    fig.tight_layout()
    png = out / "tolerance.png"
    fig.savefig(png, dpi=110)
    return {"tolerance_csv": csv_path, "tolerance_md": md_path, "tolerance_png": png}
