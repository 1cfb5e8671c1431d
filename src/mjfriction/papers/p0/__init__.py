"""P0, the Karnopp servo: over/under-compensation, the retuned compensator gain, design 2's gain k.

:mod:`.retune` searches the compensator gain g that restores design 1's response (P0: g = 0.66 against
over-compensation, 1.3 against under-compensation); :mod:`.reproduce` (``mjfriction p0-report``) reruns
Fig. 4 and the design-2 cases of Figs. 6-8.
"""

from __future__ import annotations

from . import cli as _cli  # noqa: F401  (registers the p0-report subcommand)
