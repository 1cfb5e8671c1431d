"""Summary metrics of a run (written to ``summary.json``)."""

from __future__ import annotations

import numpy as np

from .stickslip import stick_intervals

__all__ = ["summarize"]


def summarize(data, *, tail: float = 20.0, creep_tol: float = 1e-9) -> dict:
    """Metrics of a run: stick intervals, tracking error, friction estimate.

    Parameters
    ----------
    data : RunData
        The logged signals.
    tail : float
        Length (s) of the final window for the steady-state error metrics.
    creep_tol : float
        Velocity (m/s) below which the joint counts as stuck.
    """
    out: dict = {}
    st = data.signals.get("/state/true")
    if st is None or len(st["t"]) == 0:
        return out
    t = st["t"]
    out["samples"] = int(len(t))
    out["t_end_s"] = float(t[-1])
    if "v" in st:
        iv = stick_intervals(t, st["v"], min_duration=1.0, tol=creep_tol)
        out["stick_intervals_over_1s"] = len(iv)
        out["longest_stick_s"] = max((b - a for a, b in iv), default=0.0)
        late = [(a, b) for a, b in iv if b > t[-1] - tail]
        out["stick_intervals_in_tail"] = len(late)
        out["max_abs_velocity"] = float(np.max(np.abs(st["v"])))
    ref = data.signals.get("/reference")
    if ref is not None and "x" in st:
        e = ref["x_d"] - st["x"]
        w = t >= t[-1] - tail
        out["rms_error_m"] = float(np.sqrt(np.mean(e ** 2)))
        out["max_abs_error_tail_m"] = float(np.max(np.abs(e[w])))
        out["final_error_m"] = float(e[-1])
    est = data.signals.get("/friction/estimate")
    fr = data.signals.get("/friction/true")
    if est is not None and "F_hat" in est and fr is not None:
        names = [n for n in fr if n != "t"]
        if names:
            w = t >= t[-1] - tail
            err = est["F_hat"] - fr[names[0]]
            out["friction_estimate_rms_error_tail"] = float(np.sqrt(np.nanmean(err[w] ** 2)))
        if "mu_hat" in est:
            out["mu_hat_final"] = float(est["mu_hat"][-1])
    return {k: (round(v, 12) if isinstance(v, float) else v) for k, v in out.items()}
