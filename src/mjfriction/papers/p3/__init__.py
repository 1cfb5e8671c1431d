"""P3, Kamalizadeh 2004: the two-inertia rotor's transfer function and FRF, the observer's SPR region, reports.

:mod:`.frf` derives eq. (1.2) from the compiled model and checks it against an FRF measured on the
simulated rotor as the report measured its own; :mod:`.observer_region` maps where the reduced-order
observer's error dynamics are SPR and simulates them; :mod:`.reproduce` (``mjfriction p3-report``)
reruns every reproduction.
"""

from __future__ import annotations

from . import cli as _cli  # noqa: F401  (registers the p3-report subcommand)
