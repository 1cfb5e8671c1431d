"""P1's reproductions in one call (``mjfriction p1-report [--quick] [--out DIR]``).

* Section II-A: the open-loop stick-slip of ``p1_closed_form`` against the closed form of the first
  cycle's stop time (:mod:`.closed_form`, P1 eq. 10);
* Fig. 5: PID + feed-forward without compensation (``p1_pid``): stick-slip stairs;
* Figs. 6 and 7 (left): with the Friedland-Park observer (``p1_observer``): no stick after the transient,
  the error within 1 mm, the estimate of mu converging to the true 4 N;
* Fig. 5 under each reading of the friction law (:data:`READINGS`): the dead zones in numbers.

``quick`` changes nothing (the runs take seconds). Writes ``p1.md``/``.csv`` (our numbers beside P1's claims),
the two figures, ``checks.json`` and ``p1_report.json``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...analysis.intervals import stick_intervals
from ...paths import scenarios_dir
from ...reporting.reproduction import Context, Part, Table, run_stages
from ...run.runner import run_scenario

__all__ = ["reproduce", "stairs", "READINGS", "STAGES"]

# The readings of P1's friction law tried against Fig. 5 (docs/p1-wagon.md, "Dead zones"): name, what it is,
# and the [friction] table that replaces p1_pid's. P1 section IV prints alpha0 = 8 N, alpha2 = 12 N·s/m,
# x_stri = 5e-3 m/s; mu is not printed (assumed 4 N, or 6 N to show it does not matter).
READINGS = (
    ("printed, weakening (shipped p1_pid)",
     "eqs. (11), (15): F = max(mu + (alpha0-mu) exp(-abs(v)/x_stri) - alpha2 abs(v), 0)", None),
    ("printed, weakening, mu = 6 N", "as above, mu = 6 N (assumed)",
     {"law": "tustin", "alpha0": 8.0, "mu": 6.0, "alpha2": 12.0, "x_stri": 0.005}),
    ("printed, alpha2 viscous", "Tustin 1947 + viscous: F = mu + (alpha0-mu) exp(-abs(v)/x_stri) + alpha2 abs(v)",
     {"law": "stribeck", "fs": 8.0, "fk": 4.0, "viscous": 12.0, "v_stribeck": 0.005, "shape": 1.0}),
    ("variant p1_pid_weak (not printed)", "weakening with alpha2 = 2 N·s/m, mu = 6 N", "p1_pid_weak"),
)


def stairs(res) -> dict:
    """Fig. 5's stairs in numbers: dead zones (velocity zero >= 1 s), their median after the first (the first
    is the start-up's, while the PID winds up to break away), the start of the first after 30 s (P1: "between
    30 s and 35 s"), the largest jump between dead zones (m) and the peak velocity (m/s)."""
    t, x, v = (res.signal("/state/true", k) for k in ("t", "x", "v"))
    iv = stick_intervals(t, v, min_duration=1.0)
    dur = [b - a for a, b in iv]
    jumps = [float(np.interp(iv[k + 1][0], t, x) - np.interp(iv[k][1], t, x)) for k in range(len(iv) - 1)]
    later = [a for a, _ in iv if a >= 30.0]
    return {"dead_zones": len(iv), "median_dead_zone_s": float(np.median(dur[1:])) if len(dur) > 1 else float("nan"),
            "first_after_30s": later[0] if later else float("nan"),
            "largest_jump_m": max(jumps) if jumps else float("nan"), "peak_velocity": float(np.max(v))}


def _reading(friction):
    """The p1_pid run with another [friction] table (a shipped scenario's name runs that scenario)."""
    import tomllib

    from ...run.scenario import validate_raw

    if friction is None or isinstance(friction, str):
        return run_scenario(scenarios_dir() / f"{friction or 'p1_pid'}.toml")
    path = scenarios_dir() / "p1_pid.toml"
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    raw["friction"] = dict(friction)
    return run_scenario(validate_raw(raw, str(path)))


def _closed_form(ctx: Context) -> Part:
    """Section II-A: the open-loop stick-slip's first slip against t2 = 2 t1 of eq. 10."""
    from .closed_form import closed_form

    ctx.progress("P1: open-loop stick-slip against the closed form (section II-A)")
    cf_run = run_scenario(scenarios_dir() / "p1_closed_form.toml")
    sc, law = cf_run.scenario, next(iter(cf_run.scenario.friction.values()))
    cf = closed_form(m=sc.plant.mass, k=sc.plant.stiffness, v1=sc.plant.drive_velocity, alpha0=law.fs_pos,
                     fd=law.fk_pos)
    t, mode = cf_run.signal("/friction/mode", "t"), cf_run.signal("/friction/mode", "wagon_slide.mode")
    slip = np.flatnonzero(mode == 0)
    stop = t[np.flatnonzero((mode == 1) & (t > t[slip[0]]))[0]] if len(slip) else float("nan")
    first_slip = stop - t[slip[0]] if len(slip) else float("nan")  # the time origin of eq. 10: break-away
    ctx.results["closed_form"] = (cf, first_slip)
    return Part()


def _figs5_7(ctx: Context) -> Part:
    """Figs. 5-7: the PID without and with the Friedland-Park observer, beside P1's claims."""
    from ...analysis.plots import plot_run

    over: list[str] = []  # P1's 100 s runs take seconds: the quick form is the full one
    part, rows, results = Part(), [], {}
    for name, fig in (("p1_pid", "P1 Fig. 5: PID + feed-forward, no friction compensation (stick-slip stairs)"),
                      ("p1_observer", "P1 Figs. 6-7 (left): PID + feed-forward + Friedland-Park observer")):
        ctx.progress(f"P1: {name}")
        res = run_scenario(scenarios_dir() / f"{name}.toml", over)
        t, v = res.signal("/state/true", "t"), res.signal("/state/true", "v")
        late = t > 20.0
        iv = stick_intervals(t, v, min_duration=1.0)
        results[name] = {"stick_intervals_over_1s": len(iv),
                         "stick_intervals_after_20s": len(stick_intervals(t[late], v[late], min_duration=1.0)),
                         "max_abs_error_tail": res.summary["max_abs_error_tail"],
                         "mu_hat_final": res.summary.get("mu_hat_final", float("nan"))}
        part.files[name] = plot_run(res.data, ctx.out / f"{name}.png", fig, res.scenario.contract)
        rows.append([name, *results[name].values()])
    hdr = ["scenario", "stick intervals > 1 s", "after 20 s", "max abs error in the tail (m)", "mu_hat final (N)"]
    rows.append(["P1's claim", "stairs without the observer", "none with it", "small with it", "4 (the true mu)"])
    part.files["table"] = Table("p1", "P1 Figs. 5-7: stick-slip without compensation, none with the observer",
                                "P1's 100 s runs; stick = velocity zero for over 1 s.", hdr, rows)
    part.summary.update(results)
    ctx.results.update(results)
    return part


def _readings(ctx: Context) -> Part:
    """Fig. 5 under each reading of the friction law (:data:`READINGS`): the dead zones in numbers."""
    ctx.progress("P1: the friction law's readings against Fig. 5's dead zones")
    read_rows, readings = [], {}
    for name, law, friction in READINGS:
        st = stairs(_reading(friction))
        readings[name] = st
        read_rows.append([name, law, *st.values()])
    read_rows.append(["P1 Fig. 5", "-", "stairs", "about 5", "30 (to 35)", "-", "-"])
    ctx.results["readings"] = readings
    return Part(files={"readings": Table(
        "p1_readings", "P1 Fig. 5: the friction law's readings against the dead zones",
        "p1_pid (PID + feed-forward, no compensation, 100 s) under each reading; P1's printed alpha0 = 8 N, "
        "alpha2 = 12 N·s/m, x_stri = 5e-3 m/s unless said.",
        ["reading", "law", "dead zones > 1 s", "median after the first (s)", "first after 30 s (s)",
         "largest jump (m)", "peak velocity (m/s)"], read_rows)}, summary={"readings": readings})


def _criteria(ctx: Context) -> Part:
    """The shape criteria of Figs. 5-7 and section II-A."""
    pid, obs = ctx.results["p1_pid"], ctx.results["p1_observer"]
    printed = ctx.results["readings"][READINGS[0][0]]
    cf, first_slip = ctx.results["closed_form"]
    return Part(checks=[
        ("Fig. 5: stick-slip stairs without compensation (dead zones > 1 s)", pid["stick_intervals_over_1s"],
         ">= 3", pid["stick_intervals_over_1s"] >= 3),
        ("Fig. 5: median dead zone after the first, P1's printed law (s; P1 about 5)",
         printed["median_dead_zone_s"], "3 to 10", 3.0 <= printed["median_dead_zone_s"] <= 10.0),
        ("Fig. 6: no stick after the transient with the observer", obs["stick_intervals_after_20s"], "0",
         obs["stick_intervals_after_20s"] == 0),
        ("Fig. 6: tracking error in the tail with the observer (m)", obs["max_abs_error_tail"], "< 1e-3",
         obs["max_abs_error_tail"] < 1e-3),
        ("Fig. 7 left: the estimate of mu converges to 4 N", obs["mu_hat_final"], "within 0.1 %",
         abs(obs["mu_hat_final"] / 4.0 - 1) < 1e-3),
        ("section II-A: the first slip's duration against t2 = 2 t1 of eq. 10 (s)", first_slip,
         f"within 0.1 % of {cf.t2:.5g}", abs(first_slip / cf.t2 - 1) < 1e-3)])


STAGES = (_closed_form, _figs5_7, _readings, _criteria)
"""P1's reproduction, stage by stage (:mod:`mjfriction.reporting.reproduction`)."""


def reproduce(out: str | Path, quick: bool = False, progress=print) -> dict[str, Path]:
    """Run P1's reproductions into ``out`` (module docstring; ``quick`` changes nothing)."""
    return run_stages(out, STAGES, quick=quick, progress=progress, summary="p1_report")
