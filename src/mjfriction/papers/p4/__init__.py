"""P4, Leonard & Krishnaprasad: reports, paper-only metrics, the calibration, the native cross-check.

Registered here (:mod:`mjfriction.registry`): the sweep reports of :mod:`.reports` (Tables 1-3,
Figs. 5, 7-9), the adaptive-estimate metrics below, and the ``mjfriction crosscheck`` and
``mjfriction p4-calibrate`` subcommands (:mod:`.crosscheck`, on the native ``dcmotor`` twin of
:mod:`.dcmotor_native`; :mod:`.calibration`). The benchmark's step design is generic control design:
:mod:`mjfriction.design.pid_tuning`.
"""

from __future__ import annotations

import numpy as np

from ... import registry
from ...analysis.pairing import friction_with_velocity
from . import cli as _cli  # noqa: F401  (registers the crosscheck subcommand)

__all__ = ["p4_metrics"]


# matplotlib (the reports) is imported when first used, not when the package is loaded: a run that logged
# an adaptive estimate loads it for its metrics.
def _report(name: str):
    def run(rows, sweep, out):
        from .reports import REPORTS
        return REPORTS[name](rows, sweep, out)
    run.__doc__ = f"P4 sweep report {name!r} (:mod:`.reports`)."
    return run


for _name in ("p4_table1", "p4_table2", "p4_fig5"):
    registry.reports.register(name=_name)(_report(_name))


@registry.metrics.register(table={
    "fk_hat_final": ("N·m", "adaptive kinetic-friction estimate at the end (AEC I, II)"),
    "fk_hat_mean_window": ("N·m", "mean adaptive kinetic-friction estimate over the RMS window (AEC I, II)"),
    "fk_fit_window": ("N·m", "least-squares fit c of the true friction to c*sgn(v) over the RMS window: "
                      "the kinetic level a Coulomb-regressor estimate (AEC I, II) can at best reach on this run"),
    "omega_mean_window": ("1/s", "mean predictor omega over the window (AEC III)"),
}, needs=("/friction/estimate:fk_hat", "/friction/estimate:omega"))
def p4_metrics(data, settings, windows) -> dict:
    """AEC I/II kinetic estimates against the Coulomb fit of the true friction; AEC III's mean omega."""
    out = {}
    est = data.signals.get("/friction/estimate")
    fr = data.signals.get("/friction/true")
    names = [n for n in fr if n != "t"] if fr is not None else []
    if est is None or "F_hat" not in est or not names:
        return out
    win = windows.rms
    if "fk_hat" in est:
        out["fk_hat_final"] = float(est["fk_hat"][-1])
        if win is not None:
            out["fk_hat_mean_window"] = float(np.mean(est["fk_hat"][win]))
            # each force beside the velocity it was computed from (analysis.pairing)
            v, f, exact = friction_with_velocity(data, names[0], "v")
            w = win[1:] if exact else win
            sgn = np.sign(v[w])  # least squares of Tf = c*sgn(v): c = <Tf sgn> / <sgn^2>
            if sgn.any():
                out["fk_fit_window"] = float(np.dot(f[w], sgn) / np.dot(sgn, sgn))
    if "omega" in est and win is not None:
        out["omega_mean_window"] = float(np.mean(est["omega"][win]))
    return out
