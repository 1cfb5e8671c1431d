"""Closed forms of P1's open-loop stick-slip (the wagon, constant dynamic friction).

Merzouki et al. 2002 (P1) section II-A: constant dynamic friction ``Fd``,
static level ``alpha0 > Fd``, no dash-pot (``c = 0``), driver at constant
velocity ``v1``, time origin at breakaway (string force = ``alpha0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StickSlipClosedForm", "closed_form"]


@dataclass(frozen=True)
class StickSlipClosedForm:
    """Event times of one stick-slip cycle (s) and the string force at the stop (N)."""

    t1: float
    """Velocity peak (P1 eq. 10)."""
    t2: float
    """Stop, ``t2 = 2*t1`` (P1 section II-A)."""
    t3: float
    """Next breakaway: the string force is back at ``alpha0``."""
    force_at_stop: float

    def position(self, t: np.ndarray, *, m: float, k: float, v1: float, alpha0: float, fd: float) -> np.ndarray:
        """Wagon position during the slip ``0 <= t <= t2`` (P1 eq. 8)."""
        w0 = math.sqrt(k / m)
        return v1 * t + (alpha0 - fd) / k * (1 - np.cos(w0 * t)) - v1 / w0 * np.sin(w0 * t)


def closed_form(*, m: float, k: float, v1: float, alpha0: float, fd: float) -> StickSlipClosedForm:
    """Event times of P1 section II-A (see the module docstring).

    ``t1 = (pi + atan(-(alpha0 - Fd)*w0/(k*v1)))/w0`` with ``w0 = sqrt(k/m)``
    (P1 eq. 10), ``t2 = 2*t1``; the string force at the stop is
    ``alpha0 + k*(v1*t2 - x(t2))`` and, the wagon held, it grows at ``k*v1``
    until ``alpha0``: ``t3 = t2 + (alpha0 - F(t2))/(k*v1)``.
    """
    w0 = math.sqrt(k / m)
    t1 = (math.pi + math.atan(-(alpha0 - fd) * w0 / (k * v1))) / w0
    t2 = 2.0 * t1
    th = w0 * t2
    x2 = v1 * t2 + (alpha0 - fd) / k * (1 - math.cos(th)) - v1 / w0 * math.sin(th)
    f2 = alpha0 + k * (v1 * t2 - x2)
    return StickSlipClosedForm(t1=t1, t2=t2, t3=t2 + (alpha0 - f2) / (k * v1), force_at_stop=f2)
