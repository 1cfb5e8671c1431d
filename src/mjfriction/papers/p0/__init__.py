"""P0, the Karnopp servo: over/under-compensation, the retuned compensator gain, design 2's gain k.

:mod:`.retune` searches the compensator gain g that restores design 1's response (P0: g = 0.66 against
over-compensation, 1.3 against under-compensation); :mod:`.reproduce` (``mjfriction p0-report``) reruns
Fig. 4, the design-2 cases of Figs. 6-8 and the describing-function predictions (:mod:`.df`); the sweep
report ``p0_map`` (:mod:`.reports`) maps predicted against simulated limit cycles over g and the
compensation error.
"""

from __future__ import annotations

from ... import registry
from . import cli as _cli  # noqa: F401  (registers the p0-report subcommand)


def _map(rows, sweep, out):
    """P0 sweep report ``p0_map`` (:mod:`.reports`; matplotlib is imported when it runs)."""
    from .reports import p0_map
    return p0_map(rows, sweep, out)


def _map_k(rows, sweep, out):
    """P0 sweep report ``p0_map_k`` (:mod:`.reports`)."""
    from .reports import p0_map_k
    return p0_map_k(rows, sweep, out)


registry.reports.register(name="p0_map")(_map)
registry.reports.register(name="p0_map_k")(_map_k)
