"""Velocities by direct differences of prefiltered positions (no observer), as P2 section III.D does.

Each position ``y`` is smoothed by a first-order low-pass prefilter (cut-off ``fc``), discretised by
the bilinear transform (SciPy ``signal.butter(1, fc, fs=1/T)``: ``yf(k) = b0 (y(k) + y(k-1)) - a1 yf(k-1)``),
then differenced: ``v(k) = (yf(k) - yf(k-1))/T``. ``fc = 0`` skips the prefilter (raw differences).
The first sample initialises the filter at rest on the measured value (``v = 0``).
"""

from __future__ import annotations

__all__ = ["PrefilteredDifference"]


class PrefilteredDifference:
    """Positions -> (filtered positions, velocities), sample by sample, for ``n`` signals."""

    def __init__(self, n: int, period: float, cutoff_hz: float):
        if period <= 0 or cutoff_hz < 0:
            raise ValueError("period must be positive and the cut-off non-negative")
        self.n, self.T = n, period
        if cutoff_hz > 0:
            if cutoff_hz >= 0.5 / period:
                raise ValueError(f"prefilter cut-off {cutoff_hz:g} Hz at or above the Nyquist frequency "
                                 f"{0.5 / period:g} Hz")
            from scipy.signal import butter

            b, a = butter(1, cutoff_hz, fs=1.0 / period)
            self.b0, self.b1, self.a1 = float(b[0]), float(b[1]), float(a[1])
        else:
            self.b0, self.b1, self.a1 = 1.0, 0.0, 0.0
        self.reset()

    def reset(self) -> None:
        self._y = None
        self._yf = None

    def update(self, y) -> tuple[list[float], list[float]]:
        """Filtered positions and velocities after the new measurement ``y`` (n values)."""
        y = [float(v) for v in y]
        if self._y is None:
            self._y, self._yf = list(y), list(y)
            return list(y), [0.0] * self.n
        yf = [self.b0 * yk + self.b1 * yp - self.a1 * fp for yk, yp, fp in zip(y, self._y, self._yf, strict=True)]
        v = [(f - fp) / self.T for f, fp in zip(yf, self._yf, strict=True)]
        self._y, self._yf = y, yf
        return yf, v
