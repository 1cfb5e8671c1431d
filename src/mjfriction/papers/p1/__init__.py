"""P1, Merzouki, Cadiou & M'Sirdi 2002: the sliding wagon's paper-only metrics, closed forms and Routh check.

The wagon plant (:mod:`mjfriction.plants.wagon`), its PID (:mod:`mjfriction.controllers.wagon_pid`) and
the Friedland-Park observer (:mod:`mjfriction.observers.friedland_park`) are generic layers' parts; what
only P1's results need is here: :mod:`.closed_form` (section II-A), :mod:`.routh` (eqs. 27-33) and the
metrics below.
"""

from __future__ import annotations

import numpy as np

from ... import registry
from . import cli as _cli  # noqa: F401  (registers the p1-report subcommand)

__all__ = ["p1_metrics"]


@registry.metrics.register(table={
    "spring_force_ptp_tail": ("N", "peak-to-peak string force over the tail window (P1's stick-slip amplitude; "
                              "plants with a 'spring' signal)"),
    "mu_hat_final": ("N", "Friedland-Park observer's Coulomb estimate mu_hat at the end (P1 Fig. 7 left)"),
}, needs=("/state/true:spring", "/friction/estimate:mu_hat"))
def p1_metrics(data, settings, windows) -> dict:
    """The string-force amplitude of the wagon and the observer's final mu_hat, where logged."""
    out = {}
    st = data.signals["/state/true"]
    if "spring" in st:
        out["spring_force_ptp_tail"] = float(np.ptp(st["spring"][windows.tail]))
    est = data.signals.get("/friction/estimate")
    fr = data.signals.get("/friction/true")
    if est is not None and "mu_hat" in est and "F_hat" in est and fr is not None and len(fr) > 1:
        out["mu_hat_final"] = float(est["mu_hat"][-1])
    return out
