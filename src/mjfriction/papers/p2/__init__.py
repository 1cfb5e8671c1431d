"""P2, Fang, Chen & Cheang 2001: the double inverted pendulum's identification, LQR design and reports.

:mod:`.identification` fits the pendulum's parameters to P2's printed linearisation; :mod:`.design`
compares the discrete LQR of the compiled model with the printed gain and estimates the input-unit
factor that reconciles them; :mod:`.reports` is the sweep report of the disturbance tolerance
(``p2_tolerance``); :mod:`.reproduce` (the ``mjfriction p2-report`` subcommand) reruns every
reproduction and writes its tables and figures.
"""

from __future__ import annotations

from ... import registry
from . import cli as _cli  # noqa: F401  (registers the p2-report subcommand)


def _tolerance(rows, sweep, out):
    """P2 sweep report ``p2_tolerance`` (:mod:`.reports`; matplotlib is imported when it runs)."""
    from .reports import p2_tolerance
    return p2_tolerance(rows, sweep, out)


registry.reports.register(name="p2_tolerance")(_tolerance)
