"""Amplitude and period of a (limit-cycle) oscillation in a record.

Amplitude: half the peak-to-peak value over the window. Period: ``1/f``, ``f`` the frequency of the
highest peak of the record's periodogram (SciPy ``signal.periodogram``: linear trend removed, Hann
window, zero-padded to 16 times the record for a fine frequency grid), searched above ``2/span``
(at least two whole cycles in the window): the dominant oscillation, where a fast ripple of smaller
amplitude riding on it (sensor quantisation chatter) or a slow drift would mislead a count of mean
crossings. ``nan`` for a record without variation.

A period the window cannot resolve is ``nan`` with the reason (:func:`cycle_period`): when the periodogram's
power below ``2/span`` exceeds the highest peak above it, or that peak sits on the band's lower edge, the
dominant oscillation is longer than half the window, and the search would otherwise return ``span/2``
whatever the true period.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["cycle", "cycle_period"]


def cycle_period(t: np.ndarray, y: np.ndarray) -> tuple[float, str]:
    """``(period, reason)`` of ``y(t)`` sampled uniformly: ``reason`` is ``""`` when the period is resolved,
    otherwise why it is ``nan`` (see the module docstring)."""
    from scipy.signal import periodogram

    t, y = np.asarray(t, float), np.asarray(y, float)
    if len(y) < 8:
        return math.nan, "fewer than 8 samples"
    if not np.ptp(y) > 0.0:
        return math.nan, "no variation"
    dt = float(np.median(np.diff(t)))
    span = dt * len(y)
    f, p = periodogram(y, fs=1.0 / dt, window="hann", detrend="linear", nfft=16 * len(y))
    keep = f >= 2.0 / span
    if not keep.any() or not p[keep].max() > 0.0:
        return math.nan, "no oscillation of at least two cycles in the window"
    k = int(np.argmax(p[keep]))
    slow = p[(f > 0.0) & ~keep]
    if k == 0 or (slow.size and slow.max() > p[keep][k]):
        return math.nan, (f"the dominant oscillation is longer than half the window ({span / 2:.4g} s): "
                          "lengthen analysis.tail")
    return float(1.0 / f[keep][k]), ""


def cycle(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """``(amplitude, period)`` of ``y(t)`` sampled uniformly (see the module docstring; the period ``nan``
    where it is not resolved)."""
    y = np.asarray(y, float)
    amp = 0.5 * float(np.ptp(y)) if len(y) else math.nan
    return amp, cycle_period(t, y)[0]
