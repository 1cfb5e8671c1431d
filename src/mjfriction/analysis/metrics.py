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

from .. import registry
from .intervals import stick_intervals
from .limit_cycle import cycle_period
from .settings import AnalysisSettings

__all__ = ["AnalysisSettings", "METRICS", "PER_COORDINATE", "REGIMES", "Windows", "windows", "summarize", "regime",
           "metric_base", "rounded", "metric_names", "families", "family"]


REGIMES = ("stick-slip", "stuck", "steady sliding", "oscillating", "at rest")
"""Values of the ``regime`` metric (see :func:`regime`)."""

METRICS: dict[str, tuple[str, str]] = {
    "samples": ("-", "logged samples"),
    "t_end_s": ("s", "last logged time"),
    "tail_window_s": ("s", "length of the window of the *_tail metrics: analysis.tail, or the logged run where "
                      "a run stopped early (a tail longer than run.duration is refused at load)"),
    "simulated_s": ("s", "simulated time"),
    "wall_time_s": ("s", "wall-clock time of the simulation loop"),
    "realtime_factor": ("-", "simulated / wall-clock time"),
    "mujoco_warnings": ("-", "MuJoCo warnings raised, by kind (a sweep records their total)"),
    "stick_intervals_over_1s": ("-", "stick intervals lasting at least 1 s"),
    "longest_stick_s": ("s", "longest stick interval"),
    "stick_intervals_in_tail": ("-", "stick intervals (>= 1 s) ending in the tail window"),
    "max_abs_velocity": ("coordinate unit/s", "max |v| over the run"),
    "stick_fraction_tail": ("-", "fraction of the tail window with |v| <= stick_tol"),
    "stick_fraction_run": ("-", "fraction of the whole run with |v| <= stick_tol (a start-up that sticks shows "
                           "here)"),
    "velocity_mean_tail": ("coordinate unit/s", "mean velocity over the tail window"),
    "velocity_ptp_tail": ("coordinate unit/s", "peak-to-peak velocity over the tail window"),
    "regime": ("-", "stick-slip | stuck | steady sliding | oscillating | at rest, over the tail window"),
    "rms_error": ("coordinate unit", "RMS tracking error over the run"),
    "max_abs_error_tail": ("coordinate unit", "max |q_d - q| over the tail window"),
    "max_abs_error_run": ("coordinate unit", "max |q_d - q| over the whole run (a step's size, a start-up's "
                          "overshoot)"),
    "final_error": ("coordinate unit", "q_d - q at the end"),
    "rms_error_window": ("coordinate unit", "RMS tracking error over [rms_start, rms_start + rms_length] (P4 Table 1)"),
    "rms_velocity_window": ("coordinate unit/s", "RMS velocity over the same window (P4 Fig. 5b abscissa)"),
    "cycle_amplitude_tail": ("coordinate unit", "a limit cycle's amplitude over the tail window: half the "
                             "peak-to-peak position, about the reference where the reference moves in the window "
                             "(a ramp's travel is no cycle); analysis.limit_cycle"),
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
    "command_sign_changes_per_s_run": ("1/s", "the same over the whole run (a start-up that chatters shows here)"),
    "reference_velocity_ptp_tail": ("coordinate unit/s", "peak-to-peak of the reference velocity over the tail "
                                    "window (what velocity_ptp_tail is compared with)"),
    "chatter": ("-", "true when, over the tail window, the coordinate's command changes sign in more than "
                "analysis.chatter_fraction of the logged periods and its velocity's peak-to-peak exceeds "
                "analysis.chatter_ratio times the reference velocity's (plus stick_tol); the run's line warns"),
    "chatter_run": ("-", "chatter judged the same way over the whole run"),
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


@dataclass(frozen=True)
class _Logged:
    """What each metric family reads: the logged groups, the settings and the windows."""

    data: object  # RunData
    s: AnalysisSettings
    t: np.ndarray
    win: Windows
    st: dict
    ref: dict | None
    cmd: dict | None
    coordinates: tuple
    friction_joint: str | None


def family(*names: str, per_coordinate: bool = False):
    """The registry's decorator of a generic metric family (``registry.metric_families.register``) with the
    units and meanings of ``names`` from :data:`METRICS` (each must be there)."""
    missing = set(names) - set(METRICS)
    assert not missing, f"metrics missing from METRICS: {missing}"
    return registry.metric_families.register(table={n: METRICS[n] for n in names}, per_coordinate=per_coordinate)


def families() -> list:
    """The generic metric families (:class:`~mjfriction.registry.Family`), in the order their metrics are
    written (per coordinate first, coordinate by coordinate, then the run's): :func:`summarize` is their
    composition."""
    return list({id(f): f for f in registry.metric_families.values()}.values())


@family("samples", "t_end_s", "tail_window_s")
def _extent(r: _Logged) -> dict:
    return {"samples": int(len(r.t)), "t_end_s": float(r.t[-1]), "tail_window_s": float(r.t[-1] - r.t[r.win.tail][0])}


@family("simulated_s", "wall_time_s", "realtime_factor", "mujoco_warnings")
def _run_timing(r: _Logged) -> dict:
    """The run's own figures: the runner writes them (:mod:`mjfriction.run.runner`, what it measured and the
    warnings MuJoCo raised), not a function of the logged signals: nothing here."""
    return {}


@family("stick_intervals_over_1s", "longest_stick_s", "stick_intervals_in_tail", "max_abs_velocity",
        "stick_fraction_tail", "stick_fraction_run", "velocity_mean_tail", "velocity_ptp_tail", "regime",
        per_coordinate=True)
def _velocity(r: _Logged, c) -> dict:
    """Sticking and the motion's regime, from the coordinate's velocity."""
    if c.velocity not in r.st:
        return {}
    t, s, w = r.t, r.s, r.win.tail
    v = r.st[c.velocity]
    iv = stick_intervals(t, v, min_duration=1.0, tol=s.stick_tol)
    return {"stick_intervals_over_1s": len(iv), "longest_stick_s": max((b - a for a, b in iv), default=0.0),
            "stick_intervals_in_tail": len([(a, b) for a, b in iv if b > t[-1] - s.tail]),
            "max_abs_velocity": float(np.max(np.abs(v))),
            "stick_fraction_tail": float(np.mean(np.abs(v[w]) <= s.stick_tol)),
            "stick_fraction_run": float(np.mean(np.abs(v) <= s.stick_tol)),
            "velocity_mean_tail": float(np.mean(v[w])), "velocity_ptp_tail": float(np.ptp(v[w])),
            "regime": regime(v[w], s)}


@family("cycle_amplitude_tail", "cycle_period_tail", "cycle_period_tail_unresolved", per_coordinate=True)
def _cycle(r: _Logged, c) -> dict:
    """A limit cycle's amplitude and period, from the coordinate's position over the tail window."""
    if c.position not in r.st:
        return {}
    w = r.win.tail
    y = r.st[c.position][w]
    period, why = cycle_period(r.t[w], y)
    ref = r.ref[c.keys[0]][w] if r.ref is not None and c.keys and c.keys[0] in r.ref else None
    about = y - ref if ref is not None and np.ptp(ref) > 0 else y  # a moving reference: the cycle about it
    out = {"cycle_amplitude_tail": 0.5 * float(np.ptp(about)), "cycle_period_tail": None if why else period}
    if why:
        out["cycle_period_tail_unresolved"] = why
    return out


@family("command_sign_changes_per_s_tail", "reference_velocity_ptp_tail", "chatter", "command_sign_changes_per_s_run",
        "chatter_run", per_coordinate=True)
def _chatter(r: _Logged, c) -> dict:
    """Chattering: the coordinate's command's sign changes against its velocity's spread, over the tail window
    and over the whole run."""
    st, w = r.st, r.win.tail
    if not (c.velocity in st and c.command and r.cmd is not None and c.command in r.cmd and w.sum() > 1):
        return {}
    rate, ref_ptp, chatter = _chatter_in(r, c, w)
    rate_run, _, chatter_run = _chatter_in(r, c, np.ones_like(w))
    return {"command_sign_changes_per_s_tail": rate, "reference_velocity_ptp_tail": ref_ptp, "chatter": chatter,
            "command_sign_changes_per_s_run": rate_run, "chatter_run": chatter_run}


def _chatter_in(r: _Logged, c, w: np.ndarray) -> tuple[float, float, bool]:
    """(sign changes per s of the command, the reference velocity's peak-to-peak, chatter) over the window ``w``."""
    st, s, t = r.st, r.s, r.t
    sg = np.sign(r.cmd[c.command][w])
    sg = sg[sg != 0]
    changes = int(np.count_nonzero(np.diff(sg)))
    span = float(t[w][-1] - t[w][0])
    vkey = c.keys[1]
    ref_ptp = float(np.ptp(r.ref[vkey][w])) if r.ref is not None and vkey in r.ref else 0.0
    v_ptp = float(np.ptp(st[c.velocity][w]))
    return (changes / span if span > 0 else 0.0, ref_ptp,
            bool(changes > s.chatter_fraction * (int(w.sum()) - 1) and v_ptp > s.chatter_ratio * ref_ptp + s.stick_tol))


@family("rms_error", "max_abs_error_tail", "max_abs_error_run", "final_error", "rms_error_window",
        "rms_velocity_window", per_coordinate=True)
def _tracking(r: _Logged, c) -> dict:
    """The tracking error of the coordinate against its reference, over the run, the tail and the RMS window."""
    key, st, w = c.keys[0], r.st, r.win.tail
    if not (r.ref is not None and key in r.ref and c.position in st):
        return {}
    e = r.ref[key] - st[c.position]
    out = {"rms_error": float(np.sqrt(np.mean(e ** 2))), "max_abs_error_tail": float(np.max(np.abs(e[w]))),
           "max_abs_error_run": float(np.max(np.abs(e))), "final_error": float(e[-1])}
    if r.win.rms is not None:
        out["rms_error_window"] = float(np.sqrt(np.mean(e[r.win.rms] ** 2)))
        out["rms_velocity_window"] = (float(np.sqrt(np.mean(st[c.velocity][r.win.rms] ** 2)))
                                      if c.velocity in st else None)
    return out


@family("control_energy", "command_rms_tail")
def _commands(r: _Logged) -> dict:
    """Each command's energy over the run (held between samples: a left Riemann sum at the logging period) and
    its RMS over the tail window (every group has the same sample times: the recorder keeps whole samples)."""
    cmd, w = r.cmd, r.win.tail
    commands = [n for n in cmd if n != "t"] if cmd is not None else []
    out = {}
    for n in commands:
        with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's command may square to inf
            energy = float(np.sum(cmd[n][:-1] ** 2 * np.diff(cmd["t"]))) if len(cmd["t"]) > 1 else 0.0
            rms = float(np.sqrt(np.mean(cmd[n][w] ** 2)))
        out[f"control_energy.{n}" if len(commands) > 1 else "control_energy"] = energy
        out[f"command_rms_tail.{n}" if len(commands) > 1 else "command_rms_tail"] = rms
    return out


@family("saturation_fraction")
def _saturation(r: _Logged) -> dict:
    """The fraction of the logged periods each limited command sat at its actuator's range."""
    limits = json.loads(r.data.metadata.get("plant", {}).get("command_limits_json", "{}"))
    out = {}
    for n, (lo, hi) in limits.items():
        if r.cmd is not None and n in r.cmd:
            u = r.cmd[n]
            out[f"saturation_fraction.{n}"] = float(np.mean((u <= lo) | (u >= hi))) if len(u) else 0.0
    return out


def _friction_names(r: _Logged) -> list[str]:
    fr = r.data.signals.get("/friction/true")
    return [n for n in fr if n != "t"] if fr is not None else []


@family("friction_ptp_tail")
def _friction(r: _Logged) -> dict:
    """The true friction's peak-to-peak over the tail window, per frictional joint."""
    fr, names = r.data.signals.get("/friction/true"), _friction_names(r)
    return {f"friction_ptp_tail.{n}" if len(names) > 1 else "friction_ptp_tail": float(np.ptp(fr[n][r.win.tail]))
            for n in names}


@family("friction_estimate_sign_changes_per_s_tail", "friction_estimate_rms_error_tail")
def _estimate(r: _Logged) -> dict:
    """The observer's friction estimate: its sign changes over the tail window and its error against the true
    friction of the first tracked coordinate's joint (or ``friction_joint``)."""
    est, t, w = r.data.signals.get("/friction/estimate"), r.t, r.win.tail
    if est is None or "F_hat" not in est:
        return {}
    names = _friction_names(r)
    out = {}
    sg = np.sign(est["F_hat"][w])
    sg = sg[sg != 0]
    span = float(t[w][-1] - t[w][0]) if w.sum() > 1 else 0.0
    out["friction_estimate_sign_changes_per_s_tail"] = (float(np.count_nonzero(np.diff(sg))) / span
                                                        if span > 0 else 0.0)
    joint = r.friction_joint or (r.coordinates[0].joint if r.coordinates else (names[0] if names else None))
    if joint in names:
        err = est["F_hat"] - r.data.signals["/friction/true"][joint]
        out["friction_estimate_rms_error_tail"] = float(np.sqrt(np.nanmean(err[w] ** 2)))
    return out


def summarize(data, settings: AnalysisSettings | None = None, coordinates=(), *,
              friction_joint: str | None = None) -> tuple[dict, Windows | None]:
    """Metrics of a run (a subset of :data:`METRICS`, by the signals logged), and their windows: the run's
    extent, then each registered family (:func:`families`), the per-coordinate ones for every coordinate.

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
    st = data.signals.get("/state/true")
    if st is None or len(st["t"]) == 0:
        return {}, None
    t = st["t"]
    win = windows(t, s)
    logged = _Logged(data, s, t, win, st, data.signals.get("/reference"), data.signals.get("/command"),
                     tuple(coordinates), friction_joint)
    out: dict = _extent(logged)  # the run's extent first
    many = len(coordinates) > 1
    fams = families()
    for c in coordinates:
        for fam in fams:
            if fam.per_coordinate:
                out.update({f"{k}.{c.name}" if many else k: v for k, v in fam.fn(logged, c).items()})
    for fam in fams:
        if not fam.per_coordinate and fam.fn is not _extent:
            out.update(fam.fn(logged))
    unknown = {k for k in out if metric_base(k) not in METRICS}
    assert not unknown, f"metrics missing from METRICS: {unknown}"
    return rounded(out), win


def rounded(metrics: dict) -> dict:
    """Floats rounded to 12 significant decimals (the form written to summary.json)."""
    return {k: (round(v, 12) if isinstance(v, float) else v) for k, v in metrics.items()}


PER_COORDINATE = tuple(n for f in families() if f.per_coordinate for n in f.names)
"""Metrics computed for every tracked coordinate (the per-coordinate families')."""
