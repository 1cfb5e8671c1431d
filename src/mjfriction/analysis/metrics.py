"""Summary metrics of a run (written to ``summary.json``, collected by sweeps).

Every generic metric a run can report is listed in :data:`METRICS` with its
unit and meaning (the paper packages register theirs); a sweep's ``metrics``
are checked against these lists. The windows and thresholds are the
``[analysis]`` table of a scenario (:class:`AnalysisSettings`). Nothing here
knows a plant or a paper: the tracked coordinates come from the plant's
contract.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .intervals import stick_intervals
from .limit_cycle import cycle_period
from .settings import AnalysisSettings

__all__ = ["AnalysisSettings", "METRICS", "PER_COORDINATE", "REGIMES", "Windows", "windows", "summarize", "regime",
           "metric_base", "rounded", "metric_names"]


REGIMES = ("stick-slip", "stuck", "steady sliding", "oscillating", "at rest")
"""Values of the ``regime`` metric (see :func:`regime`)."""

METRICS: dict[str, tuple[str, str]] = {
    "samples": ("-", "logged samples"),
    "t_end_s": ("s", "last logged time"),
    "tail_window_s": ("s", "length of the window of the *_tail metrics: analysis.tail, or the whole logged run "
                      "where that is shorter (only the default tail may be; a longer one given is refused)"),
    "simulated_s": ("s", "simulated time"),
    "wall_time_s": ("s", "wall-clock time of the simulation loop"),
    "realtime_factor": ("-", "simulated / wall-clock time"),
    "mujoco_warnings": ("-", "MuJoCo warnings raised, by kind (a sweep records their total)"),
    "stick_intervals_over_1s": ("-", "stick intervals lasting at least 1 s"),
    "longest_stick_s": ("s", "longest stick interval"),
    "stick_intervals_in_tail": ("-", "stick intervals (>= 1 s) ending in the tail window"),
    "max_abs_velocity": ("coordinate unit/s", "max |v| over the run"),
    "stick_fraction_tail": ("-", "fraction of the tail window with |v| <= stick_tol"),
    "velocity_mean_tail": ("coordinate unit/s", "mean velocity over the tail window"),
    "velocity_ptp_tail": ("coordinate unit/s", "peak-to-peak velocity over the tail window"),
    "regime": ("-", "stick-slip | stuck | steady sliding | oscillating | at rest, over the tail window"),
    "rms_error": ("coordinate unit", "RMS tracking error over the run"),
    "max_abs_error_tail": ("coordinate unit", "max |q_d - q| over the tail window"),
    "final_error": ("coordinate unit", "q_d - q at the end"),
    "rms_error_window": ("coordinate unit", "RMS tracking error over [rms_start, rms_start + rms_length] (P4 Table 1)"),
    "rms_velocity_window": ("coordinate unit/s", "RMS velocity over the same window (P4 Fig. 5b abscissa)"),
    "cycle_amplitude_tail": ("coordinate unit", "half the peak-to-peak position over the tail window (a limit "
                             "cycle's amplitude; analysis.limit_cycle)"),
    "cycle_period_tail": ("s", "period of the dominant oscillation of the position over the tail window (highest "
                          "periodogram peak; analysis.limit_cycle); null where the window cannot resolve it"),
    "cycle_period_tail_unresolved": ("-", "why cycle_period_tail is null (present only then)"),
    "control_energy": ("command unit^2·s", "integral of the command squared over the run (P2's control energy), "
                       "per command, the command held between logged samples (exact when log_period = T)"),
    "command_rms_tail": ("command unit", "RMS of the command over the tail window (at rest: the chattering's "
                         "size, P3 Fig. 4.3), per command"),
    "saturation_fraction": ("-", "fraction of the logged control periods in which the command was at or beyond "
                            "its actuator's ctrlrange (MuJoCo applies the clamped value), per limited command; "
                            "the run's line warns above analysis.saturation_warn"),
    "command_sign_changes_per_s_tail": ("1/s", "sign changes per second of the coordinate's command over the tail "
                                        "window (logged samples)"),
    "reference_velocity_ptp_tail": ("coordinate unit/s", "peak-to-peak of the reference velocity over the tail "
                                    "window (what velocity_ptp_tail is compared with)"),
    "chatter": ("-", "true when, over the tail window, the coordinate's command changes sign in more than "
                "analysis.chatter_fraction of the logged periods and its velocity's peak-to-peak exceeds "
                "analysis.chatter_ratio times the reference velocity's (plus stick_tol); the run's line warns"),
    "friction_estimate_sign_changes_per_s_tail": ("1/s", "sign changes per second of the observer's F_hat over the "
                                                  "tail window (a compensation chattering at rest, P3 Fig. 4.3)"),
    "friction_ptp_tail": ("joint force unit (N, N·m)", "peak-to-peak true friction over the tail window"),
    "friction_estimate_rms_error_tail": ("joint force unit (N, N·m)", "RMS of the observer's F_hat - the true "
                                         "friction at the first tracked coordinate's joint, over the tail window"),
}
"""The generic metrics: name -> (unit, meaning). Per-coordinate metrics (velocity, stick and tracking
ones) carry the coordinate's unit and are named ``<metric>`` when the plant tracks one coordinate,
``<metric>.<coordinate>`` when it tracks several; ``friction_ptp_tail`` likewise per frictional
joint. Paper-specific metrics are registered by the paper packages (:mod:`mjfriction.registry`)."""

PER_COORDINATE = ("stick_intervals_over_1s", "longest_stick_s", "stick_intervals_in_tail", "max_abs_velocity",
                  "stick_fraction_tail", "velocity_mean_tail", "velocity_ptp_tail", "regime",
                  "command_sign_changes_per_s_tail", "reference_velocity_ptp_tail", "chatter", "rms_error",
                  "max_abs_error_tail", "final_error", "rms_error_window", "rms_velocity_window",
                  "cycle_amplitude_tail", "cycle_period_tail", "cycle_period_tail_unresolved")
"""Metrics computed for every tracked coordinate."""


@dataclass(frozen=True)
class Windows:
    """The sample windows of a run's metrics (boolean masks over the logged samples)."""

    t: np.ndarray  # (n,) s
    tail: np.ndarray  # (n,) bool: the last ``tail`` seconds
    rms: np.ndarray | None  # (n,) bool: [rms_start, rms_start + rms_length], None where it holds no sample


PER_COMMAND = ("control_energy", "command_rms_tail")
"""Metrics computed for every command (named like the per-coordinate ones: bare when the plant has one)."""


def metric_names(base: str, contract) -> tuple[str, ...] | None:
    """The names under which :func:`summarize` reports the generic metric ``base`` for a plant of ``contract``
    (``rms_error`` or ``rms_error.<coordinate>``, ``saturation_fraction.<command>``, ...); None for a metric
    whose names are not fixed by the contract (a paper's). What a sweep's ``metrics`` are checked against."""
    def each(names):
        names = tuple(names)
        return names if len(names) != 1 else ("",)

    if base in PER_COORDINATE:
        which = each(c.name for c in contract.coordinates)
    elif base in PER_COMMAND:
        which = each(contract.command_units)
    elif base == "saturation_fraction":  # per limited command, always suffixed
        which = tuple(contract.command_units)
    elif base == "friction_ptp_tail":
        which = each(contract.friction_joints)
    elif base in METRICS:
        which = ("",)
    else:
        return None
    return tuple(f"{base}.{w}" if w else base for w in which)


def metric_base(name: str) -> str:
    """``rms_error.shoulder`` -> ``rms_error`` (the registry name of a per-coordinate or per-joint metric)."""
    return name.split(".", 1)[0]


def regime(v: np.ndarray, settings: AnalysisSettings) -> str:
    """Motion regime of a velocity record (the tail window of a run).

    ``stuck``: stuck throughout (a stick-slip period longer than the window,
    or no breakaway); ``at rest``: not stuck exactly, but the velocity's peak-to-peak and mean within
    ``rest_tol`` (a joint held by a smooth law or the controller, creeping at round-off); ``stick-slip``:
    both stuck and slipping; otherwise
    ``steady sliding`` when the peak-to-peak velocity is within
    ``steady_tol`` of the mean speed, ``oscillating`` (a limit cycle without
    sticking) when not, ``at rest`` if the mean speed is zero.
    """
    v = np.asarray(v, dtype=float)
    still = np.abs(v) <= settings.stick_tol
    if still.all():
        return "stuck"
    mean = abs(float(np.mean(v)))
    if mean == 0.0 or (float(np.ptp(v)) <= settings.rest_tol and mean <= settings.rest_tol):
        return "at rest"
    if still.any():
        return "stick-slip"
    return "steady sliding" if float(np.ptp(v)) <= settings.steady_tol * mean else "oscillating"


def windows(t: np.ndarray, settings: AnalysisSettings) -> Windows:
    """The tail and RMS windows of the sample times ``t``."""
    s = settings
    tail = t >= t[-1] - s.tail
    rms = (t >= s.rms_start - 1e-9) & ((t < s.rms_start + s.rms_length - 1e-9) if s.rms_length > 0 else True)
    return Windows(t=t, tail=tail, rms=rms if rms.any() else None)


def summarize(data, settings: AnalysisSettings | None = None, coordinates=(), *,
              friction_joint: str | None = None) -> tuple[dict, Windows | None]:
    """Metrics of a run (a subset of :data:`METRICS`, by the signals logged), and their windows.

    Parameters
    ----------
    data : RunData
        The logged signals.
    settings : AnalysisSettings
        Tail window and thresholds (defaults if ``None``).
    coordinates : sequence of Coordinate
        The plant's tracked coordinates (position and velocity signal names,
        reference keys); per-coordinate metrics iterate over them.
    friction_joint
        Joint whose true friction the observer's ``F_hat`` is compared with
        (default: the first tracked coordinate's).
    """
    s = settings or AnalysisSettings()
    out: dict = {}
    st = data.signals.get("/state/true")
    if st is None or len(st["t"]) == 0:
        return out, None
    t = st["t"]
    win = windows(t, s)
    w = win.tail
    out["samples"] = int(len(t))
    out["t_end_s"] = float(t[-1])
    out["tail_window_s"] = float(t[-1] - t[win.tail][0])
    ref = data.signals.get("/reference")
    many = len(coordinates) > 1
    for c in coordinates:
        def put(name, value, _c=c):
            out[f"{name}.{_c.name}" if many else name] = value
        if c.velocity in st:
            v = st[c.velocity]
            iv = stick_intervals(t, v, min_duration=1.0, tol=s.stick_tol)
            put("stick_intervals_over_1s", len(iv))
            put("longest_stick_s", max((b - a for a, b in iv), default=0.0))
            put("stick_intervals_in_tail", len([(a, b) for a, b in iv if b > t[-1] - s.tail]))
            put("max_abs_velocity", float(np.max(np.abs(v))))
            put("stick_fraction_tail", float(np.mean(np.abs(v[w]) <= s.stick_tol)))
            put("velocity_mean_tail", float(np.mean(v[w])))
            put("velocity_ptp_tail", float(np.ptp(v[w])))
            put("regime", regime(v[w], s))
        if c.position in st:
            y = st[c.position][w]
            period, why = cycle_period(t[w], y)
            put("cycle_amplitude_tail", 0.5 * float(np.ptp(y)))
            put("cycle_period_tail", None if why else period)
            if why:
                put("cycle_period_tail_unresolved", why)
        cmd = data.signals.get("/command")
        if c.velocity in st and c.command and cmd is not None and c.command in cmd and w.sum() > 1:
            sg = np.sign(cmd[c.command][w])
            sg = sg[sg != 0]
            changes = int(np.count_nonzero(np.diff(sg)))
            span = float(t[w][-1] - t[w][0])
            put("command_sign_changes_per_s_tail", changes / span if span > 0 else 0.0)
            vkey = c.keys[1]
            ref_ptp = float(np.ptp(ref[vkey][w])) if ref is not None and vkey in ref else 0.0
            put("reference_velocity_ptp_tail", ref_ptp)
            v_ptp = float(np.ptp(st[c.velocity][w]))
            put("chatter", bool(changes > s.chatter_fraction * (int(w.sum()) - 1)
                                and v_ptp > s.chatter_ratio * ref_ptp + s.stick_tol))
        key = c.keys[0]
        if ref is not None and key in ref and c.position in st:
            e = ref[key] - st[c.position]
            put("rms_error", float(np.sqrt(np.mean(e ** 2))))
            put("max_abs_error_tail", float(np.max(np.abs(e[w]))))
            put("final_error", float(e[-1]))
            if win.rms is not None:
                put("rms_error_window", float(np.sqrt(np.mean(e[win.rms] ** 2))))
                put("rms_velocity_window", float(np.sqrt(np.mean(st[c.velocity][win.rms] ** 2)))
                    if c.velocity in st else None)
    # every group has the same sample times (the recorder keeps whole samples only)
    cmd = data.signals.get("/command")
    commands = [n for n in cmd if n != "t"] if cmd is not None else []
    for n in commands:  # the command is held between samples: a left Riemann sum at the logging period
        with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's command may square to inf
            energy = float(np.sum(cmd[n][:-1] ** 2 * np.diff(cmd["t"]))) if len(cmd["t"]) > 1 else 0.0
            rms = float(np.sqrt(np.mean(cmd[n][w] ** 2)))
        out[f"control_energy.{n}" if len(commands) > 1 else "control_energy"] = energy
        out[f"command_rms_tail.{n}" if len(commands) > 1 else "command_rms_tail"] = rms
    limits = json.loads(data.metadata.get("plant", {}).get("command_limits_json", "{}"))
    for n, (lo, hi) in limits.items():
        if cmd is not None and n in cmd:
            u = cmd[n]
            out[f"saturation_fraction.{n}"] = float(np.mean((u <= lo) | (u >= hi))) if len(u) else 0.0
    fr = data.signals.get("/friction/true")
    names = [n for n in fr if n != "t"] if fr is not None else []
    for n in names:
        out[f"friction_ptp_tail.{n}" if len(names) > 1 else "friction_ptp_tail"] = float(np.ptp(fr[n][w]))
    est = data.signals.get("/friction/estimate")
    joint = friction_joint or (coordinates[0].joint if coordinates else (names[0] if names else None))
    if est is not None and "F_hat" in est:
        sg = np.sign(est["F_hat"][w])
        sg = sg[sg != 0]
        span = float(t[w][-1] - t[w][0]) if w.sum() > 1 else 0.0
        out["friction_estimate_sign_changes_per_s_tail"] = (float(np.count_nonzero(np.diff(sg))) / span
                                                            if span > 0 else 0.0)
    if est is not None and "F_hat" in est and joint in names:
        err = est["F_hat"] - fr[joint]
        out["friction_estimate_rms_error_tail"] = float(np.sqrt(np.nanmean(err[w] ** 2)))
    unknown = {k for k in out if metric_base(k) not in METRICS}
    assert not unknown, f"metrics missing from METRICS: {unknown}"
    return rounded(out), win


def rounded(metrics: dict) -> dict:
    """Floats rounded to 12 significant decimals (the form written to summary.json)."""
    return {k: (round(v, 12) if isinstance(v, float) else v) for k, v in metrics.items()}
