"""Exact symmetric limit cycles of a relay feedback loop: Tsypkin's method.

The loop is ``e = -y``, ``u = M sgn(e)`` (a relay of level ``M``, with hysteresis half-width ``h`` when
``h > 0``: ``u`` switches to ``+M`` as ``e`` rises through ``+h``) and ``y = W(s) u`` with ``W`` linear and
stable or marginally stable. In a symmetric cycle of frequency ``w`` the relay's output is a square wave
``u(t) = (4M/pi) sum_{k odd} sin(k w t)/k`` and the linear part's steady output is

    ``y(t) = (4M/pi) sum_{k odd} Im[W(j k w) e^{j k w t}]/k``                              (1)

(Tsypkin, *Relay Control Systems*, 1984, ch. 3; Astrom, "Oscillations in systems with relay feedback",
IMA Vol. Math. Appl. 74, 1995, eq. 7). The switching condition ``y(0) = -h`` reads

    ``Im Lambda(w) = sum_{k odd} Im W(j k w)/k = -pi h/(4 M)``                            (2)

with ``Lambda`` the (imaginary part of) Tsypkin's locus. Unlike the describing function, which keeps only
``k = 1`` of (2) (``Im W(jw) = -pi h/(4M)``, the crossing of ``W`` with ``-1/N``), (2) is exact: every
harmonic of the square wave is kept, so the cycle's frequency and waveform are those of the loop itself.
The sum (2) is truncated after ``n`` odd harmonics; for ``W`` of relative degree ``r`` the tail falls as
``n^-r``. A cycle found here is a solution of the switching condition; its stability (the sign of ``dy/dt``
at the switch, Tsypkin's second condition) is checked by :func:`relay_cycle`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["tsypkin_im", "relay_cycle", "relay_output"]

TransferFunction = Callable[[np.ndarray], np.ndarray]  # W evaluated on an array of complex s


def _harmonics(n: int) -> np.ndarray:
    return np.arange(1, 2 * n, 2, dtype=float)


def tsypkin_im(W: TransferFunction, w: float, n: int = 100_000) -> float:
    """``Im Lambda(w)`` of eq. (2): the first ``n`` odd harmonics."""
    k = _harmonics(n)
    return float(np.sum(np.imag(W(1j * k * w)) / k))


def relay_output(W: TransferFunction, M: float, w: float, t: np.ndarray, n: int = 2000) -> np.ndarray:
    """The steady output ``y(t)`` of eq. (1) (``t = 0`` at the relay's switch to ``+M``)."""
    k = _harmonics(n)
    Wk = W(1j * k * w)
    t = np.asarray(t, float)
    return 4.0 * M / math.pi * np.imag((Wk / k)[None, :] * np.exp(1j * np.outer(t, k * w))).sum(axis=1)


def relay_cycle(W: TransferFunction, M: float, bracket: tuple[float, float], h: float = 0.0,
                n: int = 100_000, grid: int = 400) -> dict | None:
    """The cycle of the relay loop (module docstring) with its frequency in ``bracket`` (rad/s), or ``None``.

    Eq. (2) is solved on a log grid and refined by Brent's method; of its roots, those whose output moves the
    right way at the switch (``dy/dt(0-) < 0``: ``e`` rises through ``+h``, Tsypkin's second condition) and
    does not reach the other threshold in between (``y < h`` on the half period) are cycles; the one of lowest
    frequency, the fundamental, is taken (a loop with delay also has higher modes at about 3, 5, ... times
    its frequency: true periodic solutions, unstable, which a simulation does not settle into). Returns ``w``
    (rad/s), ``period`` (s), the output's
    amplitude (half its peak-to-peak over one period, ``amplitude``) and the output itself (``t``, ``y``)."""
    from scipy.optimize import brentq

    if M <= 0:
        raise ValueError(f"relay level M must be positive, got {M}")
    target = -math.pi * h / (4.0 * M)
    f = lambda w: tsypkin_im(W, w, n) - target  # noqa: E731
    ws = np.geomspace(bracket[0], bracket[1], grid)
    coarse = np.array([tsypkin_im(W, w, min(n, 2000)) - target for w in ws])  # bracketing only
    brackets = np.nonzero(np.sign(coarse[:-1]) != np.sign(coarse[1:]))[0]
    for i in brackets:  # lowest frequency first
        lo, hi = ws[max(i - 1, 0)], ws[min(i + 2, grid - 1)]  # widened: the truncated sum moves the root a little
        if np.sign(f(lo)) == np.sign(f(hi)):
            continue
        w = brentq(f, lo, hi, xtol=1e-12)
        P = 2 * math.pi / w
        t = np.linspace(0.0, P, 1001)
        y = relay_output(W, M, w, t, n=1000)
        half = t < 0.499 * P
        scale = float(np.ptp(y))
        # just before the switch e = -y rises through +h, and in between e never reaches -h (a root of (2)
        # where it does is not a cycle of this relay)
        if y[-1] - y[-2] < 0 and float(np.max(y[half][1:])) < h - 1e-6 * scale:
            t = np.linspace(0.0, P, 2001)
            y = relay_output(W, M, w, t, n=2000)
            return {"w": w, "period": P, "amplitude": 0.5 * float(np.ptp(y)), "t": t, "y": y}
    return None
