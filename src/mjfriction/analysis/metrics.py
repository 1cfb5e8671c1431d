"""Summary metrics of a run (written to ``summary.json``, collected by sweeps).

Every metric a run can report is listed in :data:`METRICS` with its unit and
meaning; a sweep's ``metrics`` are checked against this list. The windows
and thresholds are the ``[analysis]`` table of a scenario
(:class:`AnalysisSettings`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import param
from .stickslip import stick_intervals

__all__ = ["AnalysisSettings", "METRICS", "REGIMES", "summarize", "regime"]


@dataclass(frozen=True)
class AnalysisSettings:
    """The ``[analysis]`` table: windows and thresholds of the summary metrics."""

    tail: float = param(20.0, unit="s", source="assumed: long enough for a few stick-slip cycles of P1 (period 5-25 s)",
                        doc="final window of the steady-state metrics (*_tail)", min=0.0, exclusive_min=True)
    stick_tol: float = param(1e-9, unit="m/s or rad/s", source="assumed: injected static laws stick exactly (creep < 1e-12)",
                             doc="|v| at or below which the joint counts as stuck", min=0.0)
    rms_start: float = param(0.0, unit="s", min=0.0, source="P4 Table 1 ('time elapsed before error calculated')",
                             doc="start of the window of rms_error_window")
    rms_length: float = param(0.0, unit="s", min=0.0, source="P4 section 4 (16 s, 800 samples); 0: to the end",
                              doc="length of the window of rms_error_window")
    steady_tol: float = param(0.01, unit="-", source="assumed: 1 % ripple separates sliding from a limit cycle",
                              doc="velocity peak-to-peak / |mean velocity| below which sliding counts as steady",
                              min=0.0, exclusive_min=True)


REGIMES = ("stick-slip", "stuck", "steady sliding", "oscillating", "at rest")
"""Values of the ``regime`` metric (see :func:`regime`)."""

METRICS: dict[str, tuple[str, str]] = {
    "samples": ("-", "logged samples"),
    "t_end_s": ("s", "last logged time"),
    "simulated_s": ("s", "simulated time"),
    "wall_time_s": ("s", "wall-clock time of the simulation loop"),
    "realtime_factor": ("-", "simulated / wall-clock time"),
    "mujoco_warnings": ("-", "MuJoCo warnings raised, by kind (a sweep records their total)"),
    "stick_intervals_over_1s": ("-", "stick intervals lasting at least 1 s"),
    "longest_stick_s": ("s", "longest stick interval"),
    "stick_intervals_in_tail": ("-", "stick intervals (>= 1 s) ending in the tail window"),
    "max_abs_velocity": ("m/s or rad/s", "max |v| over the run"),
    "stick_fraction_tail": ("-", "fraction of the tail window with |v| <= stick_tol"),
    "velocity_mean_tail": ("m/s or rad/s", "mean velocity over the tail window"),
    "velocity_ptp_tail": ("m/s or rad/s", "peak-to-peak velocity over the tail window"),
    "friction_ptp_tail": ("N or N·m", "peak-to-peak true friction over the tail window"),
    "spring_force_ptp_tail": ("N", "peak-to-peak string force over the tail window (stick-slip amplitude; plants with a spring)"),
    "regime": ("-", "stick-slip | stuck | steady sliding | oscillating | at rest, over the tail window"),
    "rms_error_m": ("m", "RMS tracking error over the run"),
    "max_abs_error_tail_m": ("m", "max |x_d - x| over the tail window"),
    "final_error_m": ("m", "x_d - x at the end"),
    "rms_error_window": ("m or rad", "RMS tracking error over [rms_start, rms_start + rms_length] (P4 Table 1)"),
    "rms_velocity_window": ("m/s or rad/s", "RMS velocity over the same window (P4 Fig. 5b abscissa)"),
    "fk_hat_final": ("N or N·m", "adaptive kinetic-friction estimate at the end (AEC I, II)"),
    "fk_hat_mean_window": ("N or N·m", "mean adaptive kinetic-friction estimate over the RMS window (AEC I, II)"),
    "fk_fit_window": ("N or N·m", "least-squares fit c of the true friction to c*sgn(v) over the RMS window: "
                      "the kinetic level a Coulomb-regressor estimate (AEC I, II) can at best reach on this run"),
    "omega_mean_window": ("1/s", "mean predictor omega over the window (AEC III)"),
    "friction_estimate_rms_error_tail": ("N or N·m", "RMS of observer estimate - true friction over the tail window"),
    "mu_hat_final": ("N", "observer's Coulomb estimate at the end"),
}
"""Every metric a run can report: name -> (unit, meaning)."""


def regime(v: np.ndarray, settings: AnalysisSettings) -> str:
    """Motion regime of a velocity record (the tail window of a run).

    ``stuck``: stuck throughout (a stick-slip period longer than the window,
    or no breakaway); ``stick-slip``: both stuck and slipping; otherwise
    ``steady sliding`` when the peak-to-peak velocity is within
    ``steady_tol`` of the mean speed, ``oscillating`` (a limit cycle without
    sticking) when not, ``at rest`` if the mean speed is zero.
    """
    v = np.asarray(v, dtype=float)
    still = np.abs(v) <= settings.stick_tol
    if still.all():
        return "stuck"
    if still.any():
        return "stick-slip"
    mean = abs(float(np.mean(v)))
    if mean == 0.0:
        return "at rest"
    return "steady sliding" if float(np.ptp(v)) <= settings.steady_tol * mean else "oscillating"


def summarize(data, settings: AnalysisSettings | None = None) -> dict:
    """Metrics of a run (a subset of :data:`METRICS`, by the signals logged).

    Parameters
    ----------
    data : RunData
        The logged signals.
    settings : AnalysisSettings
        Tail window and thresholds (defaults if ``None``).
    """
    s = settings or AnalysisSettings()
    out: dict = {}
    st = data.signals.get("/state/true")
    if st is None or len(st["t"]) == 0:
        return out
    t = st["t"]
    w = t >= t[-1] - s.tail
    out["samples"] = int(len(t))
    out["t_end_s"] = float(t[-1])
    if "v" in st:
        v = st["v"]
        iv = stick_intervals(t, v, min_duration=1.0, tol=s.stick_tol)
        out["stick_intervals_over_1s"] = len(iv)
        out["longest_stick_s"] = max((b - a for a, b in iv), default=0.0)
        out["stick_intervals_in_tail"] = len([(a, b) for a, b in iv if b > t[-1] - s.tail])
        out["max_abs_velocity"] = float(np.max(np.abs(v)))
        out["stick_fraction_tail"] = float(np.mean(np.abs(v[w]) <= s.stick_tol))
        out["velocity_mean_tail"] = float(np.mean(v[w]))
        out["velocity_ptp_tail"] = float(np.ptp(v[w]))
        out["regime"] = regime(v[w], s)
    if "spring" in st:
        out["spring_force_ptp_tail"] = float(np.ptp(st["spring"][w]))
    # every group has the same sample times (Recorder.data trims a stopped run to whole samples)
    fr = data.signals.get("/friction/true")
    names = [n for n in fr if n != "t"] if fr is not None else []
    if names:
        out["friction_ptp_tail"] = float(np.ptp(fr[names[0]][w]))
    ref = data.signals.get("/reference")
    win = None  # the RMS window (P4 Table 1), where a reference is tracked
    if ref is not None and "x" in st:
        e = ref["x_d"] - st["x"]
        out["rms_error_m"] = float(np.sqrt(np.mean(e ** 2)))
        out["max_abs_error_tail_m"] = float(np.max(np.abs(e[w])))
        out["final_error_m"] = float(e[-1])
        win = (t >= s.rms_start - 1e-9) & ((t < s.rms_start + s.rms_length - 1e-9) if s.rms_length > 0 else True)
        if not win.any():
            win = None
        else:
            out["rms_error_window"] = float(np.sqrt(np.mean(e[win] ** 2)))
            out["rms_velocity_window"] = float(np.sqrt(np.mean(st["v"][win] ** 2))) if "v" in st else None
    est = data.signals.get("/friction/estimate")
    if est is not None and "F_hat" in est and names:
        err = est["F_hat"] - fr[names[0]]
        out["friction_estimate_rms_error_tail"] = float(np.sqrt(np.nanmean(err[w] ** 2)))
        if "mu_hat" in est:
            out["mu_hat_final"] = float(est["mu_hat"][-1])
        if "fk_hat" in est:
            out["fk_hat_final"] = float(est["fk_hat"][-1])
            if win is not None:
                out["fk_hat_mean_window"] = float(np.mean(est["fk_hat"][win]))
                sgn = np.sign(st["v"][win])  # least squares of Tf = c*sgn(v): c = <Tf sgn> / <sgn^2>
                if sgn.any():
                    out["fk_fit_window"] = float(np.dot(fr[names[0]][win], sgn) / np.dot(sgn, sgn))
        if "omega" in est and win is not None:
            out["omega_mean_window"] = float(np.mean(est["omega"][win]))
    unknown = set(out) - set(METRICS)
    assert not unknown, f"metrics missing from METRICS: {unknown}"
    return {k: (round(v, 12) if isinstance(v, float) else v) for k, v in out.items()}
