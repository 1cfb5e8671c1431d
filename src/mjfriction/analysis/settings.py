"""The ``[analysis]`` table of a scenario: windows and thresholds of the summary metrics.

Beside :class:`~mjfriction.run.loop.LoopSettings` (the ``[run]`` table), so that
loading a scenario needs nothing of :mod:`mjfriction.analysis`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..params import param

__all__ = ["AnalysisSettings"]


DEFAULT_TAIL_SHARE = 0.5
"""The share of a run the default tail covers at most (a 10 s run without ``analysis.tail`` is summarised over its
last 5 s, never over its start-up)."""


@dataclass(frozen=True)
class AnalysisSettings:
    """The ``[analysis]`` table: windows and thresholds of the summary metrics."""

    tail: float = param(20.0, unit="s",
                        source="assumed: long enough for a few stick-slip cycles of P1 (period 5-25 s); not given, "
                        "half the run where that is shorter (DEFAULT_TAIL_SHARE: a window the run has)",
                        doc="final window of the steady-state metrics (*_tail); a tail given longer than the run is "
                        "refused", min=0.0, exclusive_min=True)
    stick_tol: float = param(1e-9, unit="m/s or rad/s",
                             source="assumed: injected static laws stick exactly (creep < 1e-12)",
                             doc="|v| at or below which the joint counts as stuck", min=0.0)
    rms_start: float = param(0.0, unit="s", min=0.0, source="P4 Table 1 ('time elapsed before error calculated')",
                             doc="start of the window of rms_error_window")
    rms_length: float = param(0.0, unit="s", min=0.0, source="P4 section 4 (16 s, 800 samples); 0: to the end",
                              doc="length of the window of rms_error_window")
    rest_tol: float = param(1e-6, unit="m/s or rad/s",
                            source="assumed: a thousandth of the slowest velocity the shipped scenarios command "
                            "(P4's 1e-3 rad/s peak at 0.1 Hz is 0.16 rad/s; P1's ramp 0.05 m/s)",
                            doc="velocity peak-to-peak (and |mean|) over the tail at or below which a joint that "
                            "does not stick exactly counts as at rest, not stick-slip", min=0.0)
    steady_tol: float = param(0.01, unit="-", source="assumed: 1 % ripple separates sliding from a limit cycle",
                              doc="velocity peak-to-peak / |mean velocity| below which sliding counts as steady",
                              min=0.0, exclusive_min=True)
    saturation_warn: float = param(0.05, unit="-", source="assumed: a step's first few periods at the limit are a "
                                   "design choice, 5 % of the run is not", doc="saturation_fraction above which the "
                                   "run's line warns that a command sat at its actuator's range", min=0.0, max=1.0)
    chatter_fraction: float = param(0.2, unit="-", source="assumed: a sign change every 5 periods or more often is "
                                    "no tracking of a reference slower than the loop", doc="fraction of the tail's "
                                    "logged periods with a command sign change above which (with chatter_ratio) a "
                                    "coordinate chatters", min=0.0, max=1.0)
    chatter_ratio: float = param(2.0, unit="-", source="assumed: a velocity swinging twice as far as the reference's "
                                 "is the loop's, not the reference's", doc="velocity peak-to-peak over the "
                                 "reference velocity's above which (with chatter_fraction) a coordinate chatters",
                                 min=0.0)
