"""Amplitude and period of a (limit-cycle) oscillation in a record.

Amplitude: half the peak-to-peak value over the window. Period: ``1/f``, ``f`` the frequency of the
highest peak of the record's periodogram (SciPy ``signal.periodogram``: linear trend removed, Hann
window, zero-padded to 16 times the record for a fine frequency grid), searched above ``2/span``
(at least two whole cycles in the window): the dominant oscillation, where a fast ripple of smaller
amplitude riding on it (sensor quantisation chatter) or a slow drift would mislead a count of mean
crossings. ``nan`` for a record without variation.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["cycle"]


def cycle(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """``(amplitude, period)`` of ``y(t)`` sampled uniformly (see the module docstring)."""
    from scipy.signal import periodogram

    t, y = np.asarray(t, float), np.asarray(y, float)
    if len(y) < 8 or not np.ptp(y) > 0.0:
        return (0.5 * float(np.ptp(y)) if len(y) else math.nan), math.nan
    dt = float(np.median(np.diff(t)))
    span = dt * len(y)
    f, p = periodogram(y, fs=1.0 / dt, window="hann", detrend="linear", nfft=16 * len(y))
    keep = f >= 2.0 / span
    if not keep.any() or not p[keep].max() > 0.0:
        return 0.5 * float(np.ptp(y)), math.nan
    return 0.5 * float(np.ptp(y)), float(1.0 / f[keep][np.argmax(p[keep])])
