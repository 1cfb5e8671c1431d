"""Routh conditions of the P1 closed loop (Merzouki 2002, eqs. 27-33)."""

from __future__ import annotations

import control
import numpy as np

__all__ = ["p1_routh"]


def p1_routh(*, m: float, c: float, k: float, kp: float, kd: float, ki: float) -> tuple[bool, np.ndarray]:
    """Routh test of ``m p^3 + (c+KD) p^2 + (k+Kp) p + KI`` (P1 eq. 27) and its roots.

    For a cubic ``a3 p^3 + a2 p^2 + a1 p + a0`` the Routh array gives stability
    iff every ``a_i > 0`` and ``a2*a1 > a3*a0`` (the first-column conditions
    P1 writes as eqs. 31-33 for its state form).  The poles come from
    python-control for comparison.

    Returns
    -------
    (stable, poles)
    """
    a3, a2, a1, a0 = m, c + kd, k + kp, ki
    stable = min(a3, a2, a1, a0) > 0 and a2 * a1 > a3 * a0
    poles = control.poles(control.tf([1.0], [a3, a2, a1, a0]))
    return bool(stable), np.asarray(poles)
