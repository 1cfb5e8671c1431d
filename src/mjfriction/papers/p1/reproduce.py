"""P1's reproductions in one call (``mjfriction p1-report [--quick] [--out DIR]``).

* Section II-A: the open-loop stick-slip of ``p1_closed_form`` against the closed form of the first
  cycle's stop time (:mod:`.closed_form`, P1 eq. 10);
* Fig. 5: PID + feed-forward without compensation (``p1_pid``): stick-slip stairs;
* Figs. 6 and 7 (left): with the Friedland-Park observer (``p1_observer``): no stick after the transient,
  the error within 1 mm, the estimate of mu converging to the true 4 N.

``quick`` changes nothing (the runs take seconds). Writes ``p1.md``/``.csv`` (our numbers beside P1's claims),
the two figures, ``checks.json`` and ``p1_report.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...analysis.intervals import stick_intervals
from ...paths import scenarios_dir
from ...runner import run_scenario
from ...tables import write_table

__all__ = ["reproduce"]


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    from ...analysis.plots import plot_run
    from ...report import write_checks
    from .closed_form import closed_form

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    over: list[str] = []  # P1's 100 s runs take seconds: the quick form is the full one
    files: dict[str, Path] = {}
    progress("P1: open-loop stick-slip against the closed form (section II-A)")
    cf_run = run_scenario(scenarios_dir() / "p1_closed_form.toml")
    sc, law = cf_run.scenario, next(iter(cf_run.scenario.friction.values()))
    cf = closed_form(m=sc.plant.mass, k=sc.plant.stiffness, v1=sc.plant.drive_velocity, alpha0=law.fs_pos,
                     fd=law.fk_pos)
    t, mode = cf_run.signal("/friction/mode", "t"), cf_run.signal("/friction/mode", "wagon_slide.mode")
    slip = np.flatnonzero(mode == 0)
    stop = t[np.flatnonzero((mode == 1) & (t > t[slip[0]]))[0]] if len(slip) else float("nan")
    first_slip = stop - t[slip[0]] if len(slip) else float("nan")  # the time origin of eq. 10: break-away
    rows = []
    results = {}
    for name, fig in (("p1_pid", "P1 Fig. 5: PID + feed-forward, no friction compensation (stick-slip stairs)"),
                      ("p1_observer", "P1 Figs. 6-7 (left): PID + feed-forward + Friedland-Park observer")):
        progress(f"P1: {name}")
        res = run_scenario(scenarios_dir() / f"{name}.toml", over)
        t, v = res.signal("/state/true", "t"), res.signal("/state/true", "v")
        late = t > 20.0
        iv = stick_intervals(t, v, min_duration=1.0)
        results[name] = {"stick_intervals_over_1s": len(iv),
                         "stick_intervals_after_20s": len(stick_intervals(t[late], v[late], min_duration=1.0)),
                         "max_abs_error_tail": res.summary["max_abs_error_tail"],
                         "mu_hat_final": res.summary.get("mu_hat_final", float("nan"))}
        files[name] = plot_run(res.data, out / f"{name}.png", fig, res.scenario.contract)
        rows.append([name, *results[name].values()])
    hdr = ["scenario", "stick intervals > 1 s", "after 20 s", "max abs error in the tail (m)", "mu_hat final (N)"]
    rows.append(["P1's claim", "stairs without the observer", "none with it", "small with it", "4 (the true mu)"])
    files["table"] = write_table(out, "p1", hdr, rows,
                                 "P1 Figs. 5-7: stick-slip without compensation, none with the observer",
                                 "P1's 100 s runs; stick = velocity zero for over 1 s.")
    pid, obs = results["p1_pid"], results["p1_observer"]
    checks = [("Fig. 5: stick-slip stairs without compensation (dead zones > 1 s)", pid["stick_intervals_over_1s"],
               ">= 3", pid["stick_intervals_over_1s"] >= 3),
              ("Fig. 6: no stick after the transient with the observer", obs["stick_intervals_after_20s"], "0",
               obs["stick_intervals_after_20s"] == 0),
              ("Fig. 6: tracking error in the tail with the observer (m)", obs["max_abs_error_tail"], "< 1e-3",
               obs["max_abs_error_tail"] < 1e-3),
              ("Fig. 7 left: the estimate of mu converges to 4 N", obs["mu_hat_final"], "within 0.1 %",
               abs(obs["mu_hat_final"] / 4.0 - 1) < 1e-3)]
    checks.append(("section II-A: the first slip's duration against t2 = 2 t1 of eq. 10 (s)", first_slip,
                   f"within 0.1 % of {cf.t2:.5g}", abs(first_slip / cf.t2 - 1) < 1e-3))
    files["checks"] = write_checks(out, checks)
    (out / "p1_report.json").write_text(json.dumps(results, indent=2, default=float) + "\n")
    files["json"] = out / "p1_report.json"
    return files
