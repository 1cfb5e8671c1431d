"""What P4 does not give, fitted to its PID benchmark: the torque ripple and the computation delay.

``mjfriction p4-calibrate [--out DIR] [--workers N] [--budget N] [--seed N]``; the shipped calibration is its
default run (104 candidates, seed 1), in ``models/dcmotor/calibration/``.

P4's PID benchmark is flat below 0.5 Hz (Table 1: 0.0069, 0.0063, 0.0060 rad at 0.5, 0.25, 0.1 Hz) and its
error depends on where the motion is centred (Table 2: 0.0074 ± 0.00087 rad over 15 starts at 0.5 Hz): a
disturbance that no friction compensator removes, which P4 names as a position-dependent torque ripple
without sizing it. The friction alone (P4's kinetic level, the LuGre of ``p4_pid.toml``) gives an error
that falls with the frequency (0.0028 rad at 0.1 Hz before this fit) and no spread over starts
(± 0.0002). The unknowns fitted here:

======================  =========  ============================================================
unknown                 unit       range searched
======================  =========  ============================================================
ripple amplitude A_r    N·m        0 to 0.15 (up to 1.8 x the kinetic friction)
ripple periods N_r      1/rev      1 to 72, whole (a motor's poles or commutator segments)
ripple phase phi_r      rad        0 to 2 pi (where Table 1's start, 0 rad, falls in the ripple)
computation delay       ms         0 to 10, whole (physics steps of 1 ms); the same in seconds at
                                   50 and 100 Hz (a property of the controller's computer)
======================  =========  ============================================================

Targets: Table 1's PID column (four cells, f = 1, 0.5, 0.25, 0.1 Hz, start 0) and Table 2's PID mean and
spread (population standard deviation, as P4's ± 0.00087 is that of its 15 values) over P4's 15 starts.
Cost: the sum of the squared log-ratios simulated / P4 of the six targets (a relative misfit, the same
weight for every target). Method: CMA-ES (the ``cma`` package, seeded; N_r and the delay as integer
variables), each candidate 19 runs of ``p4_pid.toml``. The compensators' cells (AEC I-III, dither,
Table 3) are **not** targets: they judge the calibration (``mjfriction sweep p4_table1`` / ``p4_table2``).

Writes ``calibration.json`` (the best candidate, its six targets and residuals, the search's settings),
``calibration.md``/``.csv`` (the targets beside P4's) and ``history.csv`` (every candidate evaluated).
"""

from __future__ import annotations

import csv
import json
import math
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

__all__ = ["TABLE1_PID", "TABLE2_STARTS", "TABLE2_PID", "evaluate", "calibrate", "targets"]

TABLE1_PID = {1.0: 0.0106, 0.5: 0.0069, 0.25: 0.0063, 0.1: 0.0060}
"""P4 Table 1, PID benchmark: RMS error (rad) against the frequency (Hz), start 0 rad."""
TABLE2_STARTS = (-2.698, -2.484, -2.075, -1.546, -1.080, -0.709, -0.261, -0.069, 0.0, 0.086, 0.689, 1.172, 1.758,
                 2.484, 2.720)
"""P4 Table 2's initial positions (rad); the 0.5 Hz sine is centred on each."""
TABLE2_PID = (0.0074, 0.00087)
"""P4 Table 2: the PID's RMS error over the 15 starts, mean and spread (rad)."""
PHYSICS_DT_MS = 1.0
"""The P4 scenarios' physics step (ms): the delay is a whole number of them."""
BOUNDS = {"ripple_amplitude": (0.0, 0.15), "ripple_periods": (1.0, 72.0), "ripple_phase": (0.0, 2 * math.pi),
          "delay_ms": (0.0, 10.0)}


def targets() -> dict[str, float]:
    """The six targets by name (rad)."""
    out = {f"pid_{f:g}hz": v for f, v in TABLE1_PID.items()}
    out["table2_mean"], out["table2_spread"] = TABLE2_PID
    return out


def _overrides(cand: dict, period: float = 0.02) -> dict:
    return {"plant.ripple_amplitude": float(cand["ripple_amplitude"]),
            "plant.ripple_periods": float(cand["ripple_periods"]),
            "plant.ripple_phase": float(cand["ripple_phase"]),
            "run.input_delay": round(cand["delay_ms"] / PHYSICS_DT_MS) * PHYSICS_DT_MS * 1e-3 / period}


def evaluate(cand: dict, scenario: str = "p4_pid") -> dict:
    """The six targets simulated for one candidate (``ripple_amplitude``, ``ripple_periods``, ``ripple_phase``,
    ``delay_ms``), their log residuals and the cost."""
    from ...run.runner import run_scenario

    base = _overrides(cand)
    sim = {}
    for f in TABLE1_PID:
        sim[f"pid_{f:g}hz"] = run_scenario(scenario, set={**base, "reference.frequency": f}).summary["rms_error_window"]
    t2 = [run_scenario(scenario, set={**base, "reference.frequency": 0.5, "plant.initial_position": x,
                                      "reference.offset": x}).summary["rms_error_window"] for x in TABLE2_STARTS]
    sim["table2_mean"], sim["table2_spread"] = float(np.mean(t2)), float(np.std(t2))
    res = {k: math.log(sim[k] / v) for k, v in targets().items()}
    return {"candidate": dict(cand), "simulated": sim, "log_residuals": res,
            "cost": float(sum(r * r for r in res.values())), "table2_per_start": t2}


def _decode(x) -> dict:
    a, p, n, d = (float(v) for v in x)
    lo, hi = BOUNDS["ripple_periods"]
    return {"ripple_amplitude": float(np.clip(a, *BOUNDS["ripple_amplitude"])),
            "ripple_periods": float(np.clip(round(n), lo, hi)),
            "ripple_phase": float(p % (2 * math.pi)),
            "delay_ms": float(np.clip(round(d), *BOUNDS["delay_ms"]))}


def calibrate(out: str | Path, *, budget: int = 104, workers: int = 2, seed: int = 1, popsize: int = 8,
              start: dict | None = None, fix: dict | None = None, progress=print) -> dict:
    """Run the CMA-ES search (see the module docstring) into ``out``; returns the best evaluation. ``fix``
    holds unknowns at given values (e.g. ``{"delay_ms": 10.0}``: the search then moves the others only)."""
    import cma

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    x0 = start or {"ripple_amplitude": 0.05, "ripple_periods": 36.0, "ripple_phase": 1.5, "delay_ms": 5.0}
    order = ("ripple_amplitude", "ripple_phase", "ripple_periods", "delay_ms")
    scale = np.array([0.03, 1.5, 12.0, 2.0])  # the search's step in each unknown's unit
    es = cma.CMAEvolutionStrategy([x0[k] / s for k, s in zip(order, scale, strict=True)], 1.0,
                                  {"seed": seed, "verbose": -9, "maxfevals": budget, "popsize": popsize,
                                   "integer_variables": [2, 3],
                                   "bounds": [[BOUNDS["ripple_amplitude"][0] / scale[0], -1e9,
                                               BOUNDS["ripple_periods"][0] / scale[2], 0.0],
                                              [BOUNDS["ripple_amplitude"][1] / scale[0], 1e9,
                                               BOUNDS["ripple_periods"][1] / scale[2],
                                               BOUNDS["delay_ms"][1] / scale[3]]]})
    history, best = [], None
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx) as pool:
        while not es.stop() and len(history) < budget:  # budget: rounded up to whole generations
            xs = es.ask()
            cands = [{**_decode(np.asarray(x) * scale), **(fix or {})} for x in xs]
            evals = list(pool.map(evaluate, cands))
            es.tell(xs, [e["cost"] for e in evals])
            for e in evals:
                history.append(e)
                if best is None or e["cost"] < best["cost"]:
                    best = e
            progress(f"P4 calibration: {len(history)} of {budget} candidates, best cost {best['cost']:.4f} "
                     f"({_label(best['candidate'])})")
    _write(out, best, history, {"budget": budget, "seed": seed, "start": x0, "popsize": popsize, "fixed": fix or {}})
    return best


def _label(c: dict) -> str:
    return (f"A_r {c['ripple_amplitude']:.4f} N·m, N_r {c['ripple_periods']:g}, phi_r {c['ripple_phase']:.3f} rad, "
            f"delay {c['delay_ms']:g} ms")


def _write(out: Path, best: dict, history: list[dict], settings: dict) -> None:
    from ...reporting.tables import write_table

    (out / "calibration.json").write_text(json.dumps({"best": best, "search": settings,
                                                       "targets": targets()}, indent=2) + "\n")
    names = list(targets())
    with open(out / "history.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([*best["candidate"], *[f"sim_{n}" for n in names], "cost"])
        for e in history:
            w.writerow([*e["candidate"].values(), *[e["simulated"][n] for n in names], e["cost"]])
    rows = [[n, targets()[n], best["simulated"][n], 100 * (best["simulated"][n] / targets()[n] - 1)] for n in names]
    write_table(out, "calibration", ["target", "P4 (rad)", "simulated (rad)", "difference (%)"], rows,
                "P4: the ripple and the delay fitted to the PID benchmark",
                f"Best of {len(history)} candidates (CMA-ES, seed {settings['seed']}): {_label(best['candidate'])}; "
                f"cost {best['cost']:.4f} (sum of squared log-ratios).")
