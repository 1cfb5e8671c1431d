"""Strict positive realness of a linear system (Khalil, *Nonlinear Systems*, 3rd ed., Lemma 6.4 and
Definition 6.4), checked numerically with python-control, and its closed form for a 2-state system.

``G(s) = C (sI - A)^-1 B + D`` (single input, single output) is SPR when

1. ``A`` is Hurwitz;
2. ``Re G(jw) > 0`` for every real ``w``;
3. ``G(j inf) > 0``, or ``G(j inf) = 0`` and ``lim w^2 Re G(jw) > 0`` as ``w -> inf``.

:func:`is_spr` tests the three on a logarithmic frequency grid (``control.frequency_response``) and at
a large frequency; :func:`spr_2x2` is the closed form for ``A = [[a, b], [c, d]]``, ``B = C^T = [1, 0]``
(P3 section 3: the denominator ``s^2 - (a + d) s + (ad - bc)``, ``Re G(jw)`` with numerator
``-a w^2 - d (ad - bc)``), which reduces to the Hurwitz conditions ``-(a + d) > 0`` and
``ad - bc > 0`` whenever ``bc > 0``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["is_spr", "spr_2x2"]


def is_spr(A, B, C, D: float = 0.0, w=None) -> bool:
    """Numerical SPR test of ``(A, B, C, D)`` (see the module docstring)."""
    import control

    A = np.atleast_2d(np.asarray(A, float))
    if not np.all(np.linalg.eigvals(A).real < 0):
        return False
    sys = control.ss(A, np.reshape(B, (-1, 1)), np.reshape(C, (1, -1)), D)
    w = np.logspace(-4, 6, 2000) if w is None else np.asarray(w, float)
    resp = control.frequency_response(sys, w)
    g = np.asarray(resp.complex).reshape(-1)
    if not np.all(g.real > 0):
        return False
    if D > 0:
        return True
    big = 1e8
    g_inf = complex(np.asarray(control.frequency_response(sys, [big]).complex).reshape(-1)[0])
    return big ** 2 * g_inf.real > 0


def spr_2x2(a: float, b: float, c: float, d: float) -> bool:
    """Closed form of the SPR conditions for ``A = [[a, b], [c, d]]``, ``B = C^T = [1, 0]``, ``D = 0``."""
    det = a * d - b * c
    hurwitz = -(a + d) > 0 and det > 0
    # Re G(jw) numerator -a w^2 - d det > 0 for all w (w = 0 and w -> inf), and w^2 Re G -> -a > 0
    return bool(hurwitz and -a > 0 and -d * det > 0)
