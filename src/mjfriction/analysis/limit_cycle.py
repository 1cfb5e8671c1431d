"""Amplitude and period of a (limit-cycle) oscillation in a record.

Amplitude: half the peak-to-peak value over the window. Period: ``1/f``, ``f`` the frequency of the
highest peak of the record's periodogram (SciPy ``signal.periodogram``'s: linear trend removed, Hann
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

__all__ = ["cycle", "cycle_period", "periodogram"]


def periodogram(y: np.ndarray, fs: float, nfft: int) -> tuple[np.ndarray, np.ndarray]:
    """``(f, p)``: SciPy's ``signal.periodogram(y, fs, window="hann", detrend="linear", nfft=nfft)``
    (one-sided density, Hz and unit^2/Hz) by the same steps, from ``scipy.linalg`` and NumPy's FFT (the
    pocketfft that ``scipy.fft`` wraps too): importing ``scipy.signal`` (it pulls ``scipy.stats``) took
    0.33-0.5 s of a 2 s ``mjfriction run`` here, ``scipy.fft`` (it pulls ``scipy.special``) 0.16 s.
    The frequencies are SciPy's bit for bit and the powers agree to ~1e-15 relative
    (``tests/unit/test_analysis.py`` checks it against ``scipy.signal``)."""
    import scipy.linalg

    n = len(y)
    a = np.ones((n, 2))  # scipy.signal.detrend(type="linear"): the least-squares line on (k/n, 1) removed
    a[:, 0] = np.arange(1, n + 1, dtype=float) / n
    col = np.array(y, float).reshape(n, 1)
    x = (col - a @ scipy.linalg.lstsq(a, col)[0]).reshape(n)
    w = 0.5 + 0.5 * np.cos(np.linspace(-np.pi, np.pi, n + 1))[:-1]  # the periodic Hann window
    z = np.fft.rfft(w * x, n=nfft)
    p = (z.real * z.real + z.imag * z.imag) / (fs * float((w * w).sum()))
    p[1:] *= 2.0  # one-sided: every bin but 0 (and the Nyquist bin of an even nfft) counts twice
    if nfft % 2 == 0:
        p[-1] /= 2.0
    return np.fft.rfftfreq(nfft, 1.0 / fs), p


def cycle_period(t: np.ndarray, y: np.ndarray) -> tuple[float, str]:
    """``(period, reason)`` of ``y(t)`` sampled uniformly: ``reason`` is ``""`` when the period is resolved,
    otherwise why it is ``nan`` (see the module docstring)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    if len(y) < 8:
        return math.nan, "fewer than 8 samples"
    if not np.ptp(y) > 0.0:
        return math.nan, "no variation"
    dt = float(np.median(np.diff(t)))
    span = dt * len(y)
    f, p = periodogram(y, 1.0 / dt, 16 * len(y))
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
