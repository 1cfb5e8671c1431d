"""Describing functions by harmonic balance: the first harmonic of a nonlinearity's response to ``a sin(wt)``.

``N(a, w) = (b1 + j a1)/a`` with ``a1 = (2/P) int y cos(wt) dt``, ``b1 = (2/P) int y sin(wt) dt`` over one
period ``P`` of the (periodic, steady) output ``y`` (Gelb & Vander Velde, *Multiple-Input Describing
Functions*, 1968, ch. 2; Khalil, *Nonlinear Systems*, section 7.2). :func:`first_harmonic` computes it from
samples; :func:`static_df` evaluates a static (memoryless or hysteretic) nonlinearity over one period of its
input, as python-control's ``describing_function`` does; the closed forms below are the textbook ones the
tool is tested against:

* ideal relay of level ``M``: ``4M/(pi a)``;
* relay with hysteresis (level ``M``, half-width ``h``, ``a > h``):
  ``(4M/(pi a)) (sqrt(1 - (h/a)^2) - j h/a)``;
* saturation of slope 1 at ``+-c`` (``a > c``): ``(2/pi)(asin(c/a) + (c/a) sqrt(1 - (c/a)^2))``.

A dynamic block (a mass with stick-slip friction, its compensator) depends on ``w`` as well and has no
period-independent form: python-control's helpers (rate-independent nonlinearities) do not apply there;
its ``N(a, w)`` is the first harmonic of a simulated steady response.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["first_harmonic", "static_df", "relay", "relay_hysteresis", "saturation"]


def first_harmonic(t: np.ndarray, y: np.ndarray, w: float, a: float) -> complex:
    """``N = (b1 + j a1)/a`` of samples ``y(t)`` covering whole periods of ``w`` (trapezoidal quadrature)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    span = t[-1] - t[0]
    b1 = 2.0 / span * np.trapezoid(y * np.sin(w * t), t)
    a1 = 2.0 / span * np.trapezoid(y * np.cos(w * t), t)
    return complex(b1, a1) / a


def static_df(f: Callable[[float], float], a: float, n: int = 4000, periods: int = 2) -> complex:
    """Describing function of ``f`` (called sample by sample: it may hold a state, as a hysteresis does) at the
    amplitude ``a``; the last of ``periods`` periods is used (the first lets a hysteresis settle)."""
    th = np.linspace(0.0, 2 * math.pi * periods, n * periods + 1)
    y = np.array([f(a * math.sin(x)) for x in th])
    last = th >= 2 * math.pi * (periods - 1)
    return first_harmonic(th[last], y[last], 1.0, a)


def relay(M: float, a: float) -> float:
    """Ideal relay of level ``M``."""
    return 4.0 * M / (math.pi * a)


def relay_hysteresis(M: float, h: float, a: float) -> complex:
    """Relay of level ``M`` with hysteresis half-width ``h`` (``a > h``)."""
    r = h / a
    return 4.0 * M / (math.pi * a) * complex(math.sqrt(1.0 - r * r), -r)


def saturation(c: float, a: float) -> float:
    """Unit-slope saturation at ``+-c``."""
    if a <= c:
        return 1.0
    r = c / a
    return 2.0 / math.pi * (math.asin(r) + r * math.sqrt(1.0 - r * r))
